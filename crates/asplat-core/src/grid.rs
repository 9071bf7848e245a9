//! A uniform grid over items' bounding boxes, for the exact queries of
//! the error figures: the distance to a mesh ([`crate::mesh_distance`])
//! and the discs whose bounding cylinder holds a point
//! ([`crate::metrics`]). Items much larger than the typical one are left
//! out ([`BoxGrid::holds`]) for their callers' own index, so one giant item
//! cannot fill the grid.
use glam::DVec3;

/// An item spanning more cells than this along an axis is not listed.
pub(crate) const SMALL_SPAN: usize = 4;
/// At most this many cells per item (and never more than 2²²).
const CELLS_PER_ITEM: usize = 8;

/// A uniform grid listing items (triangles, discs) by the cells their
/// bounding boxes overlap (compressed rows: `start[c]..start[c + 1]` into
/// `items`). Every point of an item's box lies in a cell that lists it.
pub(crate) struct BoxGrid {
    origin: DVec3,
    /// the side of a cell
    pub(crate) side: f64,
    /// cells along x, y, z
    pub(crate) dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl BoxGrid {
    /// Cells `scale` times the median item's largest box side (so at 1–1.5
    /// a typical item spans one or two cells an axis); an item spanning
    /// more than [`SMALL_SPAN`] cells is left out ([`BoxGrid::holds`]).
    /// Item t's box is `box_of(t)`, t < n, asked again as needed rather
    /// than held (a mesh's triangle boxes were 48 bytes a face: on igea the
    /// largest allocation of the whole fit).
    pub(crate) fn new(n: usize, box_of: impl Fn(usize) -> (DVec3, DVec3), scale: f64) -> Self {
        let empty = Self {
            origin: DVec3::ZERO,
            side: 1.0,
            dims: [0; 3],
            start: vec![0],
            items: Vec::new(),
        };
        if n == 0 {
            return empty;
        }
        let mut sides: Vec<f64> = (0..n)
            .map(|t| {
                let (a, b) = box_of(t);
                (b - a).max_element()
            })
            .collect();
        let mid = sides.len() / 2;
        let median = *sides.select_nth_unstable_by(mid, f64::total_cmp).1;
        drop(sides);
        let (lo, hi) = (0..n).fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), t| {
                let (a, b) = box_of(t);
                (lo.min(a), hi.max(b))
            },
        );
        let extent = hi - lo;
        if !extent.is_finite() {
            return empty;
        }
        let budget = (CELLS_PER_ITEM * n).min(1 << 22) as f64;
        let mut cell = (scale * median).max(extent.max_element() * 1e-6);
        if !(cell > 0.0) {
            cell = 1.0;
        }
        let count = |cell: f64| {
            let d = (extent / cell).floor() + 1.0;
            d.x * d.y * d.z
        };
        while count(cell) > budget {
            cell *= (count(cell) / budget).cbrt().max(1.01);
        }
        let d = (extent / cell).floor() + 1.0;
        let mut g = Self {
            origin: lo,
            side: cell,
            dims: [d.x as usize, d.y as usize, d.z as usize],
            start: Vec::new(),
            items: Vec::new(),
        };
        let cells = g.dims.iter().product::<usize>();
        // counted into start[c + 1], summed to each row's start, used as
        // each row's cursor (which leaves it at the row's end: the next
        // row's start), then moved back one row
        let mut start = vec![0u32; cells + 1];
        g.each_cell(n, &box_of, |c, _| start[c + 1] += 1);
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut items = vec![0; start[cells] as usize];
        g.each_cell(n, &box_of, |c, t| {
            items[start[c] as usize] = t;
            start[c] += 1;
        });
        start.copy_within(0..cells, 1);
        start[0] = 0;
        g.start = start;
        g.items = items;
        g
    }

    /// Whether no item is listed.
    pub(crate) fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Visits (cell, item) for every listed item and cell it overlaps.
    fn each_cell(
        &self,
        n: usize,
        box_of: &impl Fn(usize) -> (DVec3, DVec3),
        mut f: impl FnMut(usize, u32),
    ) {
        for t in 0..n {
            let b = &box_of(t);
            if !self.holds(b) {
                continue;
            }
            let (lo, hi) = (self.index(b.0), self.index(b.1));
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        f(self.flat([x, y, z]), t as u32);
                    }
                }
            }
        }
    }

    /// Whether an item with this bounding box is listed.
    pub(crate) fn holds(&self, b: &(DVec3, DVec3)) -> bool {
        if self.dims[0] == 0 || !(b.0.is_finite() && b.1.is_finite()) {
            return false;
        }
        let (lo, hi) = (self.index(b.0), self.index(b.1));
        (0..3).all(|k| hi[k] - lo[k] < SMALL_SPAN)
    }

    /// The cell of p, clamped to the grid.
    pub(crate) fn index(&self, p: DVec3) -> [usize; 3] {
        let c = ((p - self.origin) / self.side).floor();
        let clamp = |v: f64, d: usize| v.clamp(0.0, (d - 1) as f64) as usize;
        [
            clamp(c.x, self.dims[0]),
            clamp(c.y, self.dims[1]),
            clamp(c.z, self.dims[2]),
        ]
    }

    /// The cells of the box [q − r, q + r], clamped to the grid.
    pub(crate) fn range(&self, q: DVec3, r: f64) -> ([usize; 3], [usize; 3]) {
        (self.index(q - r), self.index(q + r))
    }

    /// How many cells the grid has.
    pub(crate) fn len(&self) -> usize {
        self.dims.iter().product()
    }

    /// How many cells the box of cells [lo, hi] holds.
    pub(crate) fn cells(lo: [usize; 3], hi: [usize; 3]) -> usize {
        (0..3).map(|k| hi[k] - lo[k] + 1).product()
    }

    /// The row of a cell.
    pub(crate) fn flat(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// The items listed in the cell of row `c`.
    pub(crate) fn cell(&self, c: usize) -> &[u32] {
        &self.items[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// The items whose boxes may hold p (a superset: those listed in p's
    /// cell; none when p lies outside the grid).
    pub(crate) fn at(&self, p: DVec3) -> &[u32] {
        if self.is_empty() {
            return &[];
        }
        let c = ((p - self.origin) / self.side).floor();
        let inside = (0..3).all(|k| c[k] >= 0.0 && c[k] < self.dims[k] as f64);
        if !inside {
            return &[];
        }
        self.cell(self.flat([c.x as usize, c.y as usize, c.z as usize]))
    }
}

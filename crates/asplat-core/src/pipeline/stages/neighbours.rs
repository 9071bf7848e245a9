//! Stage 1, the neighbours (paper §2.3.1): the cloud in Morton order and every
//! point's k_normal nearest neighbours, in one table.
use super::{Fit, Surface};
use crate::cloud::PointCloud;
use crate::mesh_distance::MeshDistance;
use crate::neighbors::NeighborIndex;
use crate::pipeline::order::spatial_sort;
use crate::pipeline::{FitConfig, PointFrames, Progress, Selection, StageTimes};
use glam::Vec3;
use std::sync::Mutex;
use std::time::Instant;

impl<'a> Fit<'a> {
    /// Stage 1: the cloud in Morton order and every point's neighbours. A
    /// cloud handed over (a mesh's densified points, a filtered scan) goes
    /// once it is sorted: only the fit's copy stays. `meshed`: the points
    /// are a mesh's.
    pub fn neighbors(
        cloud: std::borrow::Cow<'_, PointCloud>,
        meshed: bool,
        cfg: &'a FitConfig,
        progress: &dyn Progress,
    ) -> Self {
        let t0 = Instant::now();
        let (sorted, perm) = spatial_sort(&cloud);
        drop(cloud);
        let cloud = sorted;
        let n = cloud.len();
        let stride = cfg.k_normal.min(n - 1) + 1;
        progress.start("neighbors", n as u64);
        let index = NeighborIndex::new(&cloud.positions);
        let knn = crate::neighbors::all_knn(&cloud.positions, &index, stride);
        progress.inc(n as u64);
        let times = StageTimes {
            neighbors: t0.elapsed().as_secs_f64(),
            ..StageTimes::default()
        };
        Self {
            cfg,
            perm,
            index,
            knn,
            stride,
            k_fit: cfg.k.min(n - 1),
            frames: PointFrames {
                normals: Vec::new(),
                offsets: Vec::new(),
                h: Vec::new(),
            },
            spacing_at: Vec::new(),
            spacing: 0.0,
            noise: 0.0,
            local_noise: Vec::new(),
            degenerate: 0,
            times,
            cloud,
            memo: None,
            step_memo: None,
            error_floor: matches!(
                cfg.selection,
                Selection::ErrorBound { .. } | Selection::ErrorBoundAtMost(_)
            ),
            meshed,
            surface: None,
            discard_normals: std::sync::OnceLock::new(),
            whole: Mutex::default(),
            trials: Default::default(),
        }
    }

    /// The input's mesh, for the overhang trim: a patch point's distance to
    /// the surface, not to the nearest vertex (a coarse mesh's vertices lie
    /// a spacing or more apart, so a point half a spacing past an open
    /// edge stood within the vertex test's 1.5 spacings).
    /// `lent`, where it indexes these very slices, is used in place of a
    /// mesh of the fit's own (the caller measures the error with it after:
    /// one index built, not two; 16 ms of the bunny's whole process).
    pub fn with_surface(
        mut self,
        points: &'a [Vec3],
        faces: &'a [[u32; 3]],
        lent: Option<&'a MeshDistance<'a>>,
    ) -> Self {
        if !faces.is_empty() {
            self.surface = Some(match lent.filter(|m| m.is_over(points, faces)) {
                Some(m) => Surface::Lent(m),
                None => Surface::Own(MeshDistance::new(points, faces)),
            });
        }
        self
    }

    /// The points the outlier filter finds strays (indices into this fit's
    /// Morton-ordered cloud), from the neighbour table already made.
    pub fn strays(&self, f: &crate::pipeline::OutlierFilter) -> Vec<bool> {
        crate::pipeline::outliers::strays_in(&self.cloud.positions, &self.knn, self.stride, f)
    }

    /// The fit's cloud without the points `drop` marks, and for each kept
    /// point its index in the input cloud.
    pub fn without(&self, drop: &[bool]) -> (PointCloud, Vec<u32>) {
        let keep: Vec<u32> = (0..self.cloud.len() as u32)
            .filter(|&i| !drop[i as usize])
            .collect();
        let input = keep.iter().map(|&i| self.perm[i as usize]).collect();
        (self.cloud.subset(&keep), input)
    }

    /// The neighbour row of point i (itself first).
    pub(super) fn row(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        self.knn[i * self.stride..(i + 1) * self.stride]
            .iter()
            .filter(|&&j| j != u32::MAX)
            .map(|&j| j as usize)
    }
}

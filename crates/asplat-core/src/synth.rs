//! Procedural shapes for the demo and the tests, with analytic normals.
use crate::cloud::PointCloud;
use glam::{DVec3, Vec3};

/// A tiny deterministic generator (SplitMix64) for jitter, so shapes are
/// identical on every platform.
#[derive(Debug, Clone)]
pub struct SplitMix(u64);

impl SplitMix {
    /// Seeded generator.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [−1, 1).
    pub fn sym(&mut self) -> f64 {
        2.0 * self.next_f64() - 1.0
    }
}

/// `n` directions of a Fibonacci lattice on the unit sphere, jittered by
/// `jitter` (a fraction of the lattice spacing).
pub fn fibonacci_sphere(n: usize, jitter: f64, seed: u64) -> Vec<DVec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut rng = SplitMix::new(seed);
    let spacing = (4.0 * std::f64::consts::PI / n as f64).sqrt();
    (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * i as f64;
            let d = DVec3::new(r * phi.cos(), z, r * phi.sin());
            let t = DVec3::new(
                rng.next_f64() - 0.5,
                rng.next_f64() - 0.5,
                rng.next_f64() - 0.5,
            );
            (d + t * (jitter * spacing)).normalize()
        })
        .collect()
}

/// A sphere of radius `radius` sampled with `n` points, with normals.
pub fn sphere(n: usize, radius: f64, seed: u64) -> PointCloud {
    let dirs = fibonacci_sphere(n, 0.3, seed);
    PointCloud {
        positions: dirs.iter().map(|d| (*d * radius).as_vec3()).collect(),
        normals: Some(dirs.iter().map(|d| d.as_vec3()).collect()),
        colors: None,
        faces: Vec::new(),
        ..PointCloud::default()
    }
}

/// Radius of the "blob": a sphere with bumps at three scales.
pub fn blob_radius(d: DVec3) -> f64 {
    let (x, y, z) = (d.x, d.y, d.z);
    1.0 + 0.18 * (3.0 * x).sin() * (2.0 * y).cos()
        + 0.06 * (7.0 * y + 1.0).sin() * (6.0 * z).cos()
        + 0.015 * (17.0 * z).sin() * (15.0 * x + 0.5).cos()
}

/// A star-shaped blob with detail at several scales, `n` points, with
/// normals (numerical gradient of the radial function) and colours by
/// height.
pub fn blob(n: usize, seed: u64) -> PointCloud {
    let dirs = fibonacci_sphere(n, 0.3, seed);
    let f = |p: DVec3| p.length() - blob_radius(p.normalize());
    let mut pos = Vec::with_capacity(n);
    let mut nrm = Vec::with_capacity(n);
    let mut col = Vec::with_capacity(n);
    for d in dirs {
        let p = d * blob_radius(d);
        let e = 1e-6;
        let g = DVec3::new(
            f(p + DVec3::X * e) - f(p - DVec3::X * e),
            f(p + DVec3::Y * e) - f(p - DVec3::Y * e),
            f(p + DVec3::Z * e) - f(p - DVec3::Z * e),
        )
        .normalize();
        pos.push(p.as_vec3());
        nrm.push(g.as_vec3());
        let t = ((p.y + 1.2) / 2.4).clamp(0.0, 1.0);
        col.push([
            (60.0 + 180.0 * t) as u8,
            (120.0 + 60.0 * (1.0 - t)) as u8,
            (200.0 - 140.0 * t) as u8,
        ]);
    }
    PointCloud {
        positions: pos,
        normals: Some(nrm),
        colors: Some(col),
        faces: Vec::new(),
        ..PointCloud::default()
    }
}

/// A thin closed plate: the points at distance `c` from the flat unit disc
/// in the z = 0 plane (flat top and bottom faces 2c apart, a half-round
/// rim), sampled at spacing `spacing` with jitter; returns the cloud and the
/// true outward normals. No normals are put in the cloud.
pub fn thin_plate(spacing: f64, c: f64, seed: u64) -> (PointCloud, Vec<Vec3>) {
    let mut rng = SplitMix::new(seed);
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    let steps = (2.0 / spacing).ceil() as i64;
    for side in [1.0, -1.0] {
        for i in -steps..=steps {
            for j in -steps..=steps {
                let x = (i as f64 + 0.3 * (rng.next_f64() - 0.5)) * spacing;
                let y = (j as f64 + 0.3 * (rng.next_f64() - 0.5)) * spacing;
                if x * x + y * y <= 1.0 {
                    pos.push(Vec3::new(x as f32, y as f32, (side * c) as f32));
                    nrm.push(Vec3::new(0.0, 0.0, side as f32));
                }
            }
        }
    }
    let n_phi = (std::f64::consts::TAU / spacing).ceil() as usize;
    let n_psi = (std::f64::consts::PI * c / spacing).ceil().max(2.0) as usize;
    for a in 0..n_phi {
        let phi = (a as f64 + 0.3 * (rng.next_f64() - 0.5)) / n_phi as f64 * std::f64::consts::TAU;
        for b in 1..n_psi {
            let psi = -std::f64::consts::FRAC_PI_2 + b as f64 / n_psi as f64 * std::f64::consts::PI;
            let r = 1.0 + c * psi.cos();
            pos.push(Vec3::new(
                (r * phi.cos()) as f32,
                (r * phi.sin()) as f32,
                (c * psi.sin()) as f32,
            ));
            nrm.push(Vec3::new(
                (psi.cos() * phi.cos()) as f32,
                (psi.cos() * phi.sin()) as f32,
                psi.sin() as f32,
            ));
        }
    }
    (PointCloud::from_positions(pos), nrm)
}

/// A jittered grid of `side × side` points on the height field z = f(x, y)
/// over [−1, 1]².
pub fn height_field(side: usize, f: impl Fn(f64, f64) -> f64, seed: u64) -> PointCloud {
    let mut rng = SplitMix::new(seed);
    let step = 2.0 / (side - 1) as f64;
    let mut pos = Vec::with_capacity(side * side);
    for i in 0..side {
        for j in 0..side {
            let x = -1.0 + step * (i as f64 + 0.3 * (rng.next_f64() - 0.5));
            let y = -1.0 + step * (j as f64 + 0.3 * (rng.next_f64() - 0.5));
            pos.push(Vec3::new(x as f32, y as f32, f(x, y) as f32));
        }
    }
    PointCloud::from_positions(pos)
}

/// A star-shaped surface with known truth: p = d · ρ(d) for unit d.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Star {
    /// The unit sphere.
    Sphere,
    /// The blob of [`blob_radius`].
    Blob,
}

impl Star {
    /// ρ(d) for a unit direction d.
    pub fn radius(self, d: DVec3) -> f64 {
        match self {
            Star::Sphere => 1.0,
            Star::Blob => blob_radius(d),
        }
    }

    /// f(p) = |p| − ρ(p/|p|): zero on the surface, positive outside.
    fn implicit(self, q: DVec3) -> f64 {
        q.length() - self.radius(q.normalize_or_zero())
    }

    /// ∇f(p), by central differences.
    fn gradient(self, p: DVec3) -> DVec3 {
        let e = 1e-6;
        let f = |q: DVec3| self.implicit(q);
        DVec3::new(
            f(p + DVec3::X * e) - f(p - DVec3::X * e),
            f(p + DVec3::Y * e) - f(p - DVec3::Y * e),
            f(p + DVec3::Z * e) - f(p - DVec3::Z * e),
        ) / (2.0 * e)
    }

    /// Distance of p from the surface, to first order: |f(p)| / |∇f(p)|
    /// (exact for the sphere).
    pub fn distance(self, p: DVec3) -> f64 {
        self.implicit(p).abs() / self.gradient(p).length().max(1e-9)
    }

    /// The outward unit normal at (or near) p.
    pub fn normal(self, p: DVec3) -> DVec3 {
        self.gradient(p).normalize_or(p.normalize_or(DVec3::Z))
    }

    /// The surface as a triangle mesh of a `2m × m` longitude–latitude grid.
    pub fn mesh(self, m: usize) -> PointCloud {
        let (nu, nv) = (2 * m, m);
        let mut pos = Vec::with_capacity((nu + 1) * (nv + 1));
        for j in 0..=nv {
            let th = std::f64::consts::PI * j as f64 / nv as f64;
            for i in 0..=nu {
                let ph = std::f64::consts::TAU * i as f64 / nu as f64;
                let d = DVec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
                pos.push((d * self.radius(d)).as_vec3());
            }
        }
        let mut faces = Vec::with_capacity(2 * nu * nv);
        let at = |i: usize, j: usize| (j * (nu + 1) + i) as u32;
        for j in 0..nv {
            for i in 0..nu {
                faces.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                faces.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        PointCloud {
            positions: pos,
            faces,
            ..PointCloud::default()
        }
    }
}

/// How [`scanned`] degrades the samples, in units of the sample spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanSim {
    /// Overlapping range scans, each from its own side.
    pub scans: usize,
    /// σ of the Gaussian noise.
    pub noise: f64,
    /// Fraction of the points that are strays.
    pub outliers: f64,
    /// Strays stand 2 to this many spacings off the surface.
    pub reach: f64,
    /// Each scan after the first is moved rigidly by about this much.
    pub misregistration: f64,
}

impl Default for ScanSim {
    /// The case of the project's target: noise 0.5 spacing, 1 % strays up
    /// to 10 spacings away, 3 scans misregistered by 0.3 spacing.
    fn default() -> Self {
        Self {
            scans: 3,
            noise: 0.5,
            outliers: 0.01,
            reach: 10.0,
            misregistration: 0.3,
        }
    }
}

/// A simulated scan sees the surface where its normal is at least this
/// cosine toward the sensor (81°: range scanners drop grazing returns).
pub const SEEN_COS: f64 = 0.15;

/// Simulated overlapping range scans of `star`, about `n` points in all:
/// scan k samples the part of the surface its sensor (3 units out, in its
/// own direction) sees, with noise, strays and its own small rigid
/// misregistration. The cloud records each scan's sensor and its points'
/// scan. Returns the cloud and the sample spacing of one scan.
pub fn scanned(star: Star, n: usize, sim: &ScanSim, seed: u64) -> (PointCloud, f64) {
    let mut rng = SplitMix::new(seed);
    let scans = sim.scans.max(1);
    // each scan sees about half the surface: 2n/scans samples over the sphere
    let per = (2 * n / scans).max(8);
    let spacing = (4.0 * std::f64::consts::PI / per as f64).sqrt();
    let gauss = |rng: &mut SplitMix| {
        let (a, b) = (rng.next_f64().max(1e-300), rng.next_f64());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    };
    let g3 = |rng: &mut SplitMix| DVec3::new(gauss(rng), gauss(rng), gauss(rng));
    let mut cloud = PointCloud::default();
    let mut scan_of = Vec::new();
    let dirs = fibonacci_sphere(scans.max(2), 0.0, seed ^ 0x5eed);
    for k in 0..scans {
        let view = dirs[k];
        let sensor = view * 3.0;
        // the scan's misregistration: a small rotation and translation
        let m = if k == 0 {
            0.0
        } else {
            sim.misregistration * spacing
        };
        let axis = g3(&mut rng).normalize_or(DVec3::X);
        let rot = glam::DQuat::from_axis_angle(axis, 0.5 * m);
        let shift = g3(&mut rng).normalize_or(DVec3::Y) * (0.5 * m);
        let place = |p: DVec3| rot * p + shift;
        for d in fibonacci_sphere(per, 0.3, seed.wrapping_add(k as u64 * 7919)) {
            let p = d * star.radius(d);
            // seen from the sensor: the surface faces it, not too grazing
            // (a scanner sees no back face; occlusion by the rest of the
            // shape is not simulated)
            if (sensor - p).normalize().dot(star.normal(p)) < SEEN_COS {
                continue;
            }
            let noisy = p + g3(&mut rng) * (sim.noise * spacing);
            let q = if rng.next_f64() < sim.outliers {
                let dir = g3(&mut rng).normalize_or(DVec3::Z);
                p + dir * (2.0 + (sim.reach - 2.0).max(0.0) * rng.next_f64()) * spacing
            } else {
                noisy
            };
            cloud.positions.push(place(q).as_vec3());
            scan_of.push(k as u16);
        }
        cloud.sensors.push(place(sensor).as_vec3());
    }
    cloud.scan = Some(scan_of);
    (cloud, spacing)
}

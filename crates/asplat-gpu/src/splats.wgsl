// The GPU ray tracer of algebraic splats (paper §3, SPEC §5): the same
// intersection, blending and shading as the CPU renderer
// (asplat-render/src/splats.rs), in f32.
//
// Pass 1 (vs_splat + fs_depth): each splat is drawn as its screen bounding
// quad; the fragment traces the patch and writes the hit depth pushed back
// by δ. Pass 2 (vs_splat + fs_accum): the same quads, depth-tested (≤, no
// writes) against pass 1 with their own depth, add (αC, α) and α·normal
// into float targets. The final pass (vs_full + fs_final) normalises and
// lights the blended normal once per pixel.

struct Splat {
    origin: vec3<f32>,
    r: f32,
    u: vec3<f32>,
    hb: f32,
    v: vec3<f32>,
    pad0: f32,
    n: vec3<f32>,
    pad1: f32,
    color: vec4<f32>,
    // where its coefficients of g'(u, v) = g(Ru, Rv)/R (asplat_core::poly
    // order) start in `store`
    base: u32,
};

// The splats as stored: a flat f32 array, `stride` = 12 + K floats each
// (o, R, u, H, n, packed RGB8, then the K coefficients; v = n × u).
struct Uniforms {
    eye: vec3<f32>,
    delta: f32,
    forward: vec3<f32>,
    inv_s2: f32,
    right: vec3<f32>,
    tan_half: f32,
    up: vec3<f32>,
    aspect: f32,
    size: vec2<f32>,
    znear: f32,
    zfar: f32,
    base_color: vec3<f32>,
    // bit 0 blend, bit 1 cull back faces, bit 2 splat colours, bit 3 outlines
    flags: u32,
    degree: u32,
    normal_len: f32,
    stride: u32,
    ncoef: u32,
};

@group(0) @binding(0) var<uniform> U: Uniforms;
@group(0) @binding(1) var<storage, read> store: array<f32>;

fn load_splat(id: u32) -> Splat {
    var s: Splat;
    let b = id * U.stride;
    s.origin = vec3<f32>(store[b], store[b + 1u], store[b + 2u]);
    s.r = store[b + 3u];
    s.u = vec3<f32>(store[b + 4u], store[b + 5u], store[b + 6u]);
    s.hb = store[b + 7u];
    s.n = vec3<f32>(store[b + 8u], store[b + 9u], store[b + 10u]);
    s.v = cross(s.n, s.u);
    s.color = unpack4x8unorm(bitcast<u32>(store[b + 11u]));
    s.base = b + 12u;
    return s;
}

const BLEND: u32 = 1u;
const CULL: u32 = 2u;
const COLORS: u32 = 4u;
const OUTLINES: u32 = 8u;

// coefficient i (zero past the degree's K)
fn coef(s: Splat, i: u32) -> f32 {
    if i < U.ncoef {
        return store[s.base + i];
    }
    return 0.0;
}

// ---------------------------------------------------------------- vertex

struct QuadOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) @interpolate(flat) id: u32,
    // the eye in the splat's scaled local frame
    @location(1) @interpolate(flat) o: vec3<f32>,
};

// pixel coordinates (centre of pixel x at x + 0.5 … as the CPU's
// Camera::project, which puts pixel centres at integers) and view depth
fn project(p: vec3<f32>) -> vec3<f32> {
    let d = p - U.eye;
    let z = dot(d, U.forward);
    let px = dot(d, U.right) / z / (U.tan_half * U.aspect);
    let py = dot(d, U.up) / z / U.tan_half;
    return vec3<f32>((px + 1.0) * 0.5 * U.size.x - 0.5, (1.0 - py) * 0.5 * U.size.y - 0.5, z);
}

@vertex
fn vs_splat(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> QuadOut {
    var out: QuadOut;
    out.id = ii;
    let s = load_splat(ii);
    let to_eye = U.eye - s.origin;
    out.o = vec3<f32>(dot(to_eye, s.u), dot(to_eye, s.v), dot(to_eye, s.n)) / s.r;
    // a degenerate quad outside the clip volume draws nothing
    out.pos = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    if (U.flags & CULL) != 0u && dot(s.n, to_eye) < -0.5 * length(to_eye) {
        return out;
    }
    // screen box of the bounding cylinder's box (as the CPU's Prep)
    var lo = vec2<f32>(1e30, 1e30);
    var hi = vec2<f32>(-1e30, -1e30);
    let zr = s.hb * s.r;
    var full = false;
    for (var k = 0u; k < 8u; k++) {
        let cu = select(-s.r, s.r, (k & 1u) != 0u);
        let cv = select(-s.r, s.r, (k & 2u) != 0u);
        let cw = select(-zr, zr, (k & 4u) != 0u);
        let p = s.origin + s.u * cu + s.v * cv + s.n * cw;
        if dot(p - U.eye, U.forward) <= 1e-9 {
            full = true;
            break;
        }
        let q = project(p);
        lo = min(lo, q.xy);
        hi = max(hi, q.xy);
    }
    if full {
        lo = vec2<f32>(0.0, 0.0);
        hi = U.size;
    }
    // every hit projects inside [lo, hi] (pixel centres at integers), so
    // the pixels to trace are ceil(lo) ..= floor(hi), with a hair of
    // margin for rounding: framebuffer x from ceil(lo) to floor(hi) + 1,
    // clipped to the screen (a splat between pixel centres draws nothing)
    let b0 = max(ceil(lo - 1e-3), vec2<f32>(0.0, 0.0));
    let b1 = min(floor(hi + 1e-3) + 1.0, U.size);
    if b0.x >= b1.x || b0.y >= b1.y {
        return out;
    }
    let corner = vec2<f32>(f32(vi & 1u), f32((vi >> 1u) & 1u));
    let f = mix(b0, b1, corner);
    out.pos = vec4<f32>(f.x / U.size.x * 2.0 - 1.0, 1.0 - f.y / U.size.y * 2.0, 0.5, 1.0);
    return out;
}

// ------------------------------------------------------------ intersection

struct Hit {
    ok: bool,
    t: f32,
    u: f32,
    v: f32,
};

// world ray direction of the pixel at framebuffer position fc (its centre)
fn ray_dir(fc: vec2<f32>) -> vec3<f32> {
    let px = (fc.x / U.size.x * 2.0 - 1.0) * U.tan_half * U.aspect;
    let py = (1.0 - fc.y / U.size.y * 2.0) * U.tan_half;
    return U.forward + U.right * px + U.up * py;
}

// the re-centred ray of one intersection: p0 + s dd, s ∈ [−1, 1], t = tm + half s
struct Span {
    p0: vec3<f32>,
    dd: vec3<f32>,
    tm: f32,
    half_: f32,
};

var<private> span: Span;

fn accept(s_in: f32) -> Hit {
    var h: Hit;
    h.ok = false;
    if s_in < -1.0 - 1e-5 || s_in > 1.0 + 1e-5 {
        return h;
    }
    let s = clamp(s_in, -1.0, 1.0);
    let u = span.p0.x + s * span.dd.x;
    let v = span.p0.y + s * span.dd.y;
    if u * u + v * v > 1.0 + 1e-5 {
        return h; // a root outside the disc: skip to the next (fig. 4)
    }
    let t = span.tm + span.half_ * s;
    if t < 0.0 {
        return h;
    }
    h.ok = true;
    h.t = t;
    h.u = u;
    h.v = v;
    return h;
}

// F(s) and F'(s) for F of degree ≤ 4 (coefficients f[0..4])
var<private> fc5: array<f32, 5>;

fn feval(x: f32) -> vec2<f32> {
    var p = fc5[4];
    var d = 0.0;
    for (var i = 3; i >= 0; i--) {
        d = d * x + p;
        p = p * x + fc5[i];
    }
    return vec2<f32>(p, d);
}

// pbrt's stable quadratic: the real roots of a x² + b x + c (a ≠ 0),
// ascending; .z = 2 when real, 0 when the discriminant is negative
fn stable_quadratic(a: f32, b: f32, c: f32) -> vec3<f32> {
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return vec3<f32>(0.0, 0.0, 0.0);
    }
    let q = -0.5 * (b + select(-sqrt(disc), sqrt(disc), b >= 0.0));
    var r0 = 0.0;
    var r1 = 0.0;
    if q != 0.0 {
        r0 = q / a;
        r1 = c / q;
    }
    return vec3<f32>(min(r0, r1), max(r0, r1), 2.0);
}

// real roots of a x² + b x + c, ascending, count in .z (a nearly-zero a
// leaves the linear root)
fn quad_roots(a: f32, b: f32, c: f32) -> vec3<f32> {
    if abs(a) <= 1e-7 * (abs(b) + abs(c)) {
        if b == 0.0 {
            return vec3<f32>(0.0, 0.0, 0.0);
        }
        return vec3<f32>(-c / b, 0.0, 1.0);
    }
    return stable_quadratic(a, b, c);
}

// real roots of a x³ + b x² + c x + d (a ≠ 0), ascending, count in .w
fn cubic_roots(a: f32, b: f32, c: f32, d: f32) -> vec4<f32> {
    let p = b / a;
    let q = c / a;
    let r = d / a;
    let qq = (p * p - 3.0 * q) / 9.0;
    let rr = (2.0 * p * p * p - 9.0 * p * q + 27.0 * r) / 54.0;
    let q3 = qq * qq * qq;
    if rr * rr < q3 {
        let th = acos(clamp(rr / sqrt(q3), -1.0, 1.0));
        let m = -2.0 * sqrt(qq);
        let x0 = m * cos(th / 3.0) - p / 3.0;
        let x1 = m * cos((th + 6.2831853) / 3.0) - p / 3.0;
        let x2 = m * cos((th - 6.2831853) / 3.0) - p / 3.0;
        let lo = min(x0, min(x1, x2));
        let hi = max(x0, max(x1, x2));
        let mid = x0 + x1 + x2 - lo - hi;
        return vec4<f32>(lo, mid, hi, 3.0);
    }
    var aa = -sign(rr) * pow(abs(rr) + sqrt(rr * rr - q3), 1.0 / 3.0);
    var bb = 0.0;
    if aa != 0.0 {
        bb = qq / aa;
    }
    return vec4<f32>(aa + bb - p / 3.0, 0.0, 0.0, 1.0);
}

// the first root of F (degree m ≤ 4, in fc5) in [lo, hi] that `accept`
// takes: F is monotone between its critical points, so each bracket with a
// sign change holds one root, found by Newton inside the bracket with
// bisection as the safeguard (as roots::first_root_in on the CPU)
fn first_root(m: u32, lo: f32, hi: f32) -> Hit {
    var knots: array<f32, 5>;
    var nk = 0u;
    knots[0] = lo;
    nk = 1u;
    var crit = vec4<f32>(0.0);
    var nc = 0u;
    let scale = abs(fc5[0]) + abs(fc5[1]) + abs(fc5[2]) + abs(fc5[3]) + abs(fc5[4]);
    if m == 4u && abs(fc5[4]) > 1e-7 * scale {
        let r = cubic_roots(4.0 * fc5[4], 3.0 * fc5[3], 2.0 * fc5[2], fc5[1]);
        crit = vec4<f32>(r.xyz, 0.0);
        nc = u32(r.w);
    } else if m >= 3u {
        let r = quad_roots(3.0 * fc5[3], 2.0 * fc5[2], fc5[1]);
        crit = vec4<f32>(r.xy, 0.0, 0.0);
        nc = u32(r.z);
    } else if m == 2u {
        crit = vec4<f32>(-fc5[1] / (2.0 * fc5[2]), 0.0, 0.0, 0.0);
        nc = select(0u, 1u, fc5[2] != 0.0);
    }
    for (var i = 0u; i < nc; i++) {
        let x = crit[i];
        if x > lo && x < hi {
            knots[nk] = x;
            nk++;
        }
    }
    knots[nk] = hi;
    nk++;
    var fa = feval(knots[0]).x;
    if fa == 0.0 {
        let h = accept(knots[0]);
        if h.ok {
            return h;
        }
    }
    for (var k = 1u; k < nk; k++) {
        let a = knots[k - 1u];
        let b = knots[k];
        let fb = feval(b).x;
        if fa != 0.0 && fb != 0.0 && sign(fa) != sign(fb) {
            var l = a;
            var hh = b;
            var fl = fa;
            var x = 0.5 * (a + b);
            for (var it = 0; it < 40; it++) {
                let e = feval(x);
                if e.x == 0.0 {
                    break;
                }
                if sign(e.x) == sign(fl) {
                    l = x;
                    fl = e.x;
                } else {
                    hh = x;
                }
                var nx = 0.5 * (l + hh);
                if e.y != 0.0 {
                    let nn = x - e.x / e.y;
                    if nn > l && nn < hh {
                        nx = nn;
                    }
                }
                if abs(nx - x) <= 1e-7 * (1.0 + abs(x)) || (hh - l) <= 1e-7 * (1.0 + abs(x)) {
                    x = nx;
                    break;
                }
                x = nx;
            }
            let h = accept(x);
            if h.ok {
                return h;
            }
        } else if fb == 0.0 {
            let h = accept(b);
            if h.ok {
                return h;
            }
        }
        fa = fb;
    }
    var none: Hit;
    none.ok = false;
    return none;
}

// the ray o + t d (scaled local frame) against the patch w = g'(u, v),
// u² + v² ≤ 1, |w| ≤ hb, t ≥ 0 (intersect_local on the CPU, eq. 5)
fn intersect(s: Splat, o: vec3<f32>, d: vec3<f32>) -> Hit {
    var none: Hit;
    none.ok = false;
    let m = U.degree;
    if m <= 2u && abs(d.z) > 1e-3 * (abs(d.x) + abs(d.y) + abs(d.z)) {
        return quadric(s, o, d);
    }
    // interval inside the cylinder u² + v² ≤ 1
    let a = d.x * d.x + d.y * d.y;
    let b = 2.0 * (o.x * d.x + o.y * d.y);
    let cyl_c = o.x * o.x + o.y * o.y - 1.0;
    var t0 = -3.0e38;
    var t1 = 3.0e38;
    if a <= 1e-12 * dot(d, d) {
        if cyl_c > 0.0 {
            return none;
        }
    } else {
        let r = stable_quadratic(a, b, cyl_c);
        if r.z < 2.0 {
            return none;
        }
        t0 = r.x;
        t1 = r.y;
    }
    // and inside the slab |w| ≤ hb
    let slab = s.hb * 1.0001 + 1e-6;
    if abs(d.z) > 1e-20 {
        let inv = 1.0 / d.z;
        let ta = (-slab - o.z) * inv;
        let tb = (slab - o.z) * inv;
        t0 = max(t0, min(ta, tb));
        t1 = min(t1, max(ta, tb));
    } else if abs(o.z) > slab {
        return none;
    }
    t0 = max(t0, 0.0);
    if !(t0 <= t1) {
        return none;
    }
    span.tm = 0.5 * (t0 + t1);
    span.half_ = 0.5 * (t1 - t0);
    span.p0 = o + d * span.tm;
    span.dd = d * span.half_;
    let ux = span.p0.x;
    let uy = span.dd.x;
    let vx = span.p0.y;
    let vy = span.dd.y;
    if m <= 2u {
        let c0 = coef(s, 0u);
        let c1 = coef(s, 1u);
        let c2 = coef(s, 2u);
        let c3 = coef(s, 3u);
        let c4 = coef(s, 4u);
        let c5 = coef(s, 5u);
        let a0 = c0 + c1 * ux + c2 * vx + c3 * ux * ux + c4 * ux * vx + c5 * vx * vx - span.p0.z;
        let a1 = c1 * uy + c2 * vy + 2.0 * c3 * ux * uy + c4 * (ux * vy + uy * vx)
            + 2.0 * c5 * vx * vy - span.dd.z;
        let a2 = c3 * uy * uy + c4 * uy * vy + c5 * vy * vy;
        if abs(a2) <= 1e-6 * (abs(a1) + abs(a0)) {
            if a1 == 0.0 {
                return none;
            }
            return accept(-a0 / a1);
        }
        let r = stable_quadratic(a2, a1, a0);
        if r.z < 2.0 {
            return none;
        }
        let h = accept(r.x);
        if h.ok {
            return h;
        }
        return accept(r.y);
    }
    // F(s) = g'(ux + s uy, vx + s vy) − (p0.z + s dd.z): expand the powers
    // of the two linear forms and sum the monomials (degree 3–4)
    var up: array<array<f32, 5>, 5>;
    var vp: array<array<f32, 5>, 5>;
    for (var k = 0u; k < 5u; k++) {
        for (var j = 0u; j < 5u; j++) {
            up[k][j] = 0.0;
            vp[k][j] = 0.0;
        }
    }
    up[0][0] = 1.0;
    vp[0][0] = 1.0;
    for (var k = 1u; k <= m; k++) {
        for (var j = 0u; j <= k; j++) {
            var lo_u = 0.0;
            var hi_u = 0.0;
            var lo_v = 0.0;
            var hi_v = 0.0;
            if j < k {
                lo_u = up[k - 1u][j] * ux;
                lo_v = vp[k - 1u][j] * vx;
            }
            if j > 0u {
                hi_u = up[k - 1u][j - 1u] * uy;
                hi_v = vp[k - 1u][j - 1u] * vy;
            }
            up[k][j] = lo_u + hi_u;
            vp[k][j] = lo_v + hi_v;
        }
    }
    for (var i = 0u; i < 5u; i++) {
        fc5[i] = 0.0;
    }
    // monomial i of total degree e has exponents (e − j, j), j = i − e(e+1)/2
    var i = 0u;
    for (var e = 0u; e <= m; e++) {
        for (var j = 0u; j <= e; j++) {
            let ci = coef(s, i);
            i++;
            if ci == 0.0 {
                continue;
            }
            let ea = e - j;
            let eb = j;
            for (var ja = 0u; ja <= ea; ja++) {
                let ua = up[ea][ja] * ci;
                for (var jb = 0u; jb <= eb; jb++) {
                    fc5[ja + jb] += ua * vp[eb][jb];
                }
            }
        }
    }
    fc5[0] -= span.p0.z;
    fc5[1] -= span.dd.z;
    return first_root(m, -1.0 - 1e-5, 1.0 + 1e-5);
}

// degree ≤ 2, the ray not near parallel to the plane (quadric8 on the
// CPU): the parameter is re-centred on the plane crossing t_c = −o_z/d_z,
// so F(s) = g'(p₀ + s d) − s d_z with p₀ on the plane; every root inside
// the disc lies inside the slab, so no cylinder interval is needed (and a
// flat patch's thin slab costs no precision)
fn quadric(s: Splat, o: vec3<f32>, d: vec3<f32>) -> Hit {
    var none: Hit;
    none.ok = false;
    let tc = -o.z / d.z;
    let ux = o.x + d.x * tc;
    let vx = o.y + d.y * tc;
    let c0 = coef(s, 0u);
    let c1 = coef(s, 1u);
    let c2 = coef(s, 2u);
    let c3 = coef(s, 3u);
    let c4 = coef(s, 4u);
    let c5 = coef(s, 5u);
    let a0 = c0 + c1 * ux + c2 * vx + c3 * ux * ux + c4 * ux * vx + c5 * vx * vx;
    let a1 = c1 * d.x + c2 * d.y + 2.0 * c3 * ux * d.x + c4 * (ux * d.y + d.x * vx)
        + 2.0 * c5 * vx * d.y - d.z;
    let a2 = c3 * d.x * d.x + c4 * d.x * d.y + c5 * d.y * d.y;
    var lo = 0.0;
    var hi = 0.0;
    if abs(a2) <= 1e-6 * (abs(a1) + abs(a0)) {
        lo = -a0 / a1;
        hi = lo;
    } else {
        let r = quad_roots(a2, a1, a0);
        if r.z < 2.0 {
            return none;
        }
        lo = r.x;
        hi = r.y;
    }
    for (var k = 0; k < 2; k++) {
        let sk = select(hi, lo, k == 0);
        let t = tc + sk;
        let u = ux + sk * d.x;
        let v = vx + sk * d.y;
        if u * u + v * v <= 1.0 + 1e-5 && t >= 0.0 {
            var h: Hit;
            h.ok = true;
            h.t = t;
            h.u = u;
            h.v = v;
            return h;
        }
    }
    return none;
}

// ∇g' at (u, v)
fn grad(s: Splat, u: f32, v: f32) -> vec2<f32> {
    var gu = 0.0;
    var gv = 0.0;
    var i = 0u;
    for (var e = 0u; e <= U.degree; e++) {
        for (var j = 0u; j <= e; j++) {
            let ci = coef(s, i);
            i++;
            let a = e - j;
            let b = j;
            if a > 0u {
                gu += ci * f32(a) * pow_u(u, a - 1u) * pow_u(v, b);
            }
            if b > 0u {
                gv += ci * f32(b) * pow_u(u, a) * pow_u(v, b - 1u);
            }
        }
    }
    return vec2<f32>(gu, gv);
}

fn pow_u(x: f32, k: u32) -> f32 {
    var p = 1.0;
    for (var i = 0u; i < k; i++) {
        p *= x;
    }
    return p;
}

fn encode_depth(t: f32) -> f32 {
    return clamp((t - U.znear) / (U.zfar - U.znear), 0.0, 1.0);
}

fn trace(q: QuadOut) -> Hit {
    let s = load_splat(q.id);
    let dw = ray_dir(q.pos.xy);
    let d = vec3<f32>(dot(dw, s.u), dot(dw, s.v), dot(dw, s.n)) / s.r;
    return intersect(s, q.o, d);
}

// ---------------------------------------------------------------- pass 1

@fragment
fn fs_depth(q: QuadOut) -> @builtin(frag_depth) f32 {
    let h = trace(q);
    if !h.ok {
        discard;
    }
    var z = h.t;
    if (U.flags & BLEND) != 0u {
        z = h.t * (1.0 + U.delta);
    }
    return encode_depth(z);
}

// ---------------------------------------------------------------- pass 2

struct AccumOut {
    @location(0) color: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};

@fragment
fn fs_accum(q: QuadOut) -> AccumOut {
    let h = trace(q);
    if !h.ok {
        discard;
    }
    let s = load_splat(q.id);
    let g = grad(s, h.u, h.v);
    let nn = s.n - s.u * g.x - s.v * g.y;
    let ln = length(nn);
    var nrm = vec3<f32>(0.0);
    if ln > 0.0 {
        nrm = nn / ln;
    }
    var col = U.base_color;
    if (U.flags & COLORS) != 0u {
        col = s.color.xyz;
    }
    let rho2 = h.u * h.u + h.v * h.v;
    var alpha = 1.0;
    if (U.flags & BLEND) != 0u {
        alpha = exp(-rho2 * U.inv_s2);
    }
    if (U.flags & OUTLINES) != 0u && rho2 > 0.88 {
        // the disc's rim, drawn dark over its neighbours
        col = vec3<f32>(0.05, 0.05, 0.05);
        alpha = 50.0;
    }
    var out: AccumOut;
    out.color = vec4<f32>(col * alpha, alpha);
    out.normal = vec4<f32>(nrm * alpha, 0.0);
    out.depth = encode_depth(h.t);
    return out;
}

// ------------------------------------------------------------- final pass

@group(1) @binding(0) var accum_color: texture_2d<f32>;
@group(1) @binding(1) var accum_normal: texture_2d<f32>;

struct FullOut {
    @builtin(position) pos: vec4<f32>,
};

@vertex
fn vs_full(@builtin(vertex_index) vi: u32) -> FullOut {
    var out: FullOut;
    let x = f32((vi << 1u) & 2u);
    let y = f32(vi & 2u);
    out.pos = vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
    return out;
}

// Blinn–Phong with a head light (camera::shade on the CPU)
fn shade(base: vec3<f32>, n_in: vec3<f32>, view_dir: vec3<f32>) -> vec3<f32> {
    let v = -view_dir;
    var n = n_in;
    if dot(n, v) < 0.0 {
        n = -n;
    }
    let ndl = max(dot(n, v), 0.0);
    let spec = pow(ndl, 32.0) * 0.25;
    return base * (0.12 + 0.78 * ndl) + vec3<f32>(spec);
}

struct Resolved {
    ok: bool,
    color: vec3<f32>,
    normal: vec3<f32>,
};

fn resolve(fc: vec2<f32>) -> Resolved {
    var r: Resolved;
    r.ok = false;
    let p = vec2<i32>(fc);
    let a = textureLoad(accum_color, p, 0);
    if !(a.w > 0.0) {
        return r;
    }
    let view = normalize(ray_dir(fc));
    let an = textureLoad(accum_normal, p, 0).xyz;
    let ln = length(an);
    var nrm = vec3<f32>(0.0);
    if ln > 0.0 {
        nrm = an / ln;
    }
    if dot(nrm, view) > 0.0 {
        nrm = -nrm;
    }
    r.ok = true;
    r.normal = nrm;
    // covered pixels are never black (background is)
    r.color = max(clamp(shade(a.xyz / a.w, nrm, view), vec3<f32>(0.0), vec3<f32>(1.0)), vec3<f32>(1.0 / 255.0));
    return r;
}

struct FinalOut {
    @location(0) color: vec4<f32>,
    @location(1) normal: vec4<f32>,
};

// headless: the picture and the normals
@fragment
fn fs_final(f: FullOut) -> FinalOut {
    let r = resolve(f.pos.xy);
    var out: FinalOut;
    out.color = vec4<f32>(0.0, 0.0, 0.0, 1.0);
    out.normal = vec4<f32>(0.0);
    if r.ok {
        out.color = vec4<f32>(r.color, 1.0);
        out.normal = vec4<f32>(r.normal, 1.0);
    }
    return out;
}

// a window: the picture only, over a dark grey background
@fragment
fn fs_final_color(f: FullOut) -> @location(0) vec4<f32> {
    let r = resolve(f.pos.xy);
    if r.ok {
        return vec4<f32>(r.color, 1.0);
    }
    return vec4<f32>(0.09, 0.1, 0.12, 1.0);
}

// ---------------------------------------------------------- normal lines

struct LineOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) color: vec3<f32>,
};

fn clip_of(p: vec3<f32>) -> vec4<f32> {
    let d = p - U.eye;
    let z = dot(d, U.forward);
    let px = dot(d, U.right) / (U.tan_half * U.aspect);
    let py = dot(d, U.up) / U.tan_half;
    // clip w = z, so the perspective divide gives the pinhole projection;
    // depth as encode_depth, times w
    let zd = (z - U.znear) / (U.zfar - U.znear);
    return vec4<f32>(px, py, zd * z, z);
}

@vertex
fn vs_normal(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> LineOut {
    let s = load_splat(ii);
    var out: LineOut;
    let p = s.origin + s.n * (f32(vi) * U.normal_len * s.r);
    out.pos = clip_of(p);
    out.color = vec3<f32>(1.0, 0.55, 0.1);
    let to_eye = U.eye - s.origin;
    if (U.flags & CULL) != 0u && dot(s.n, to_eye) < 0.0 {
        out.pos = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    }
    return out;
}

@fragment
fn fs_line(l: LineOut) -> @location(0) vec4<f32> {
    return vec4<f32>(l.color, 1.0);
}

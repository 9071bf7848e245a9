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
    clip: vec3<f32>,
};

// whether (u, v) in the unit disc is on the kept side of the clip line
fn kept(clip: vec3<f32>, u: f32, v: f32) -> bool {
    return clip.x * u + clip.y * v <= clip.z + 1e-5;
}

fn accept(span: Span, s_in: f32) -> Hit {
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
    if !kept(span.clip, u, v) {
        return h; // or beyond its clip line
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

// eq. (5) for the quadric part of the patch: F(s) = g(u0 + s du, v0 + s dv)
// − (w0 + s dw) = a0 + a1 s + a2 s², returned as (a0, a1, a2)
// (ray_poly::quadric_along_ray on the CPU)
fn quadric_along_ray(s: Splat, u0: f32, du: f32, v0: f32, dv: f32, w0: f32, dw: f32) -> vec3<f32> {
    let c0 = coef(s, 0u);
    let c1 = coef(s, 1u);
    let c2 = coef(s, 2u);
    let c3 = coef(s, 3u);
    let c4 = coef(s, 4u);
    let c5 = coef(s, 5u);
    let a0 = c0 + c1 * u0 + c2 * v0 + c3 * u0 * u0 + c4 * u0 * v0 + c5 * v0 * v0 - w0;
    let a1 = c1 * du + c2 * dv + 2.0 * c3 * u0 * du + c4 * (u0 * dv + du * v0)
        + 2.0 * c5 * v0 * dv - dw;
    let a2 = c3 * du * du + c4 * du * dv + c5 * dv * dv;
    return vec3<f32>(a0, a1, a2);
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
    var span: Span;
    span.tm = 0.5 * (t0 + t1);
    span.half_ = 0.5 * (t1 - t0);
    span.p0 = o + d * span.tm;
    span.dd = d * span.half_;
    span.clip = s.clip;
    let ux = span.p0.x;
    let uy = span.dd.x;
    let vx = span.p0.y;
    let vy = span.dd.y;
    if m <= 2u {
        let a = quadric_along_ray(s, ux, uy, vx, vy, span.p0.z, span.dd.z);
        let a0 = a.x;
        let a1 = a.y;
        let a2 = a.z;
        if abs(a2) <= 1e-6 * (abs(a1) + abs(a0)) {
            if a1 == 0.0 {
                return none;
            }
            return accept(span, -a0 / a1);
        }
        let r = stable_quadratic(a2, a1, a0);
        if r.z < 2.0 {
            return none;
        }
        let h = accept(span, r.x);
        if h.ok {
            return h;
        }
        return accept(span, r.y);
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
    var fc5: array<f32, 5>;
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
    return first_root(span, fc5, m, -1.0 - 1e-5, 1.0 + 1e-5);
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
    let a = quadric_along_ray(s, ux, d.x, vx, d.y, 0.0, d.z);
    let a0 = a.x;
    let a1 = a.y;
    let a2 = a.z;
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
        if u * u + v * v <= 1.0 + 1e-5 && kept(s.clip, u, v) && t >= 0.0 {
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

// ----------------------------------------------------------------- roots

// F(s) and F'(s) for F of degree ≤ 4 (coefficients fc5[0..4])
fn feval(fc5: array<f32, 5>, x: f32) -> vec2<f32> {
    var p = fc5[4];
    var d = 0.0;
    for (var i = 3; i >= 0; i--) {
        d = d * x + p;
        p = p * x + fc5[i];
    }
    return vec2<f32>(p, d);
}

// pbrt's stable quadratic (ray_poly::stable_quadratic on the CPU): the real roots of a x² + b x + c (a ≠ 0),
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

// the first root of F (degree m ≤ 4, coefficients fc5) in [lo, hi] that `accept`
// takes: F is monotone between its critical points, so each bracket with a
// sign change holds one root, found by Newton inside the bracket with
// bisection as the safeguard (as roots::first_root_in on the CPU)
fn first_root(span: Span, fc5: array<f32, 5>, m: u32, lo: f32, hi: f32) -> Hit {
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
    var fa = feval(fc5, knots[0]).x;
    if fa == 0.0 {
        let h = accept(span, knots[0]);
        if h.ok {
            return h;
        }
    }
    for (var k = 1u; k < nk; k++) {
        let a = knots[k - 1u];
        let b = knots[k];
        let fb = feval(fc5, b).x;
        if fa != 0.0 && fb != 0.0 && sign(fa) != sign(fb) {
            var l = a;
            var hh = b;
            var fl = fa;
            var x = 0.5 * (a + b);
            for (var it = 0; it < 40; it++) {
                let e = feval(fc5, x);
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
            let h = accept(span, x);
            if h.ok {
                return h;
            }
        } else if fb == 0.0 {
            let h = accept(span, b);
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

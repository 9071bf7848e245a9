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

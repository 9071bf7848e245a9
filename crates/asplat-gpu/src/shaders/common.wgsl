// The GPU ray tracer of algebraic splats (paper §3, SPEC §5): the same
// intersection, blending and shading as the CPU renderer
// (asplat-render/src/cpu/, ray_poly.rs), in f32. One module made of these
// files, in this order: common (storage, uniforms, flags), quad (the
// splats' screen quads), roots, intersect, depth_pass, accum_pass,
// final_pass, lines (the viewer's normal lines).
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
    // the clip line (a, b, d) in the unit disc: the disc keeps
    // a·u + b·v ≤ d (asplat_core::Clip; d = 1 keeps it whole)
    clip: vec3<f32>,
    // where its coefficients of g'(u, v) = g(Ru, Rv)/R (asplat_core::poly
    // order) start in `store`
    base: u32,
};

// The splats as stored: a flat f32 array, `stride` = 15 + K floats each
// (o, R, u, H, n, packed RGB8, the clip line (a, b, d), then the K
// coefficients; v = n × u).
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
    s.clip = vec3<f32>(store[b + 12u], store[b + 13u], store[b + 14u]);
    s.base = b + 15u;
    return s;
}

// Uniforms.flags: the bits of renderer.rs's `flags` module, by name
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

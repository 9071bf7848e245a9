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

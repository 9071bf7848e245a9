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

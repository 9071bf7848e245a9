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

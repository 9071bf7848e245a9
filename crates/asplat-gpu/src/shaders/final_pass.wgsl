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

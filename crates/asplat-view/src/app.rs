//! The viewer window: winit events, the wgpu surface, the egui panel.
use crate::camera::Orbit;
use asplat_core::pipeline::Progress;
use asplat_core::SplatSet;
use asplat_gpu::{AdapterChoice, GpuContext, GpuRenderer, Overlays};
use asplat_render::{RenderConfig, UpAxis};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{channel, Receiver};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// Turns a file into splats (a splat file as is; a cloud or mesh fitted
/// with the default settings), reporting progress. The CLI supplies it.
pub type Loader =
    Arc<dyn Fn(&Path, &dyn Progress) -> Result<SplatSet, String> + Send + Sync + 'static>;

/// What the viewer is started with.
#[derive(Debug, Clone, Default)]
pub struct ViewerOptions {
    /// A file to open at once.
    pub file: Option<PathBuf>,
    /// Up axis of the models.
    pub up: Option<UpAxis>,
    /// Initial window size.
    pub size: (u32, u32),
    /// Write a screenshot here once the model is shown (scripted use).
    pub screenshot: Option<PathBuf>,
    /// Quit after that screenshot.
    pub quit_after_screenshot: bool,
}

/// Progress of a background load, shown in the panel.
#[derive(Default)]
struct LoadProgress {
    stage: Mutex<String>,
    total: AtomicU64,
    done: AtomicU64,
}

impl Progress for LoadProgress {
    fn start(&self, stage: &str, total: u64) {
        *self.stage.lock().expect("stage lock") = stage.to_string();
        self.total.store(total, Ordering::Relaxed);
        self.done.store(0, Ordering::Relaxed);
    }
    fn inc(&self, n: u64) {
        self.done.fetch_add(n, Ordering::Relaxed);
    }
}

struct Loading {
    path: PathBuf,
    progress: Arc<LoadProgress>,
    result: Receiver<Result<SplatSet, String>>,
}

struct Model {
    name: String,
    renderer: GpuRenderer,
    orbit: Orbit,
}

struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    ctx: Arc<GpuContext>,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    /// The last splat picture, kept so that a frame where only the panel
    /// changes costs no ray tracing (a window whose surface can be copied
    /// into; else every frame is traced into the surface)
    scene: Option<wgpu::Texture>,
    can_copy: bool,
}

/// What a splat picture depends on: when it is unchanged, the cached
/// picture is shown again.
type SceneKey = (Orbit, RenderConfig, Overlays, (u32, u32), u64);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Drag {
    None,
    Orbit,
    Pan,
}

struct App {
    opts: ViewerOptions,
    loader: Loader,
    gfx: Option<Gfx>,
    model: Option<Model>,
    loading: Option<Loading>,
    cfg: RenderConfig,
    auto_delta: bool,
    delta: f32,
    over: Overlays,
    show_normals: bool,
    drag: Drag,
    shift: bool,
    cursor: Option<(f32, f32)>,
    frame_times: VecDeque<f32>,
    last_frame: Option<Instant>,
    frames_with_model: u64,
    /// bumped when a model is opened
    generation: u64,
    last_scene: Option<SceneKey>,
    /// trace every frame (for timing) instead of only on change
    continuous: bool,
    shots: u32,
    message: String,
    error: Option<String>,
}

/// Opens the viewer and runs it until the window closes.
pub fn run(opts: ViewerOptions, loader: Loader) -> Result<(), String> {
    let event_loop = EventLoop::new().map_err(|e| format!("cannot open a window: {e}"))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App {
        opts,
        loader,
        gfx: None,
        model: None,
        loading: None,
        cfg: RenderConfig::default(),
        auto_delta: true,
        delta: 0.005,
        over: Overlays::default(),
        show_normals: false,
        drag: Drag::None,
        shift: false,
        cursor: None,
        frame_times: VecDeque::new(),
        last_frame: None,
        frames_with_model: 0,
        generation: 0,
        last_scene: None,
        continuous: false,
        shots: 0,
        message: String::new(),
        error: None,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| format!("window: {e}"))?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

impl App {
    fn start_gfx(&mut self, el: &ActiveEventLoop) -> Result<(), String> {
        let (w, h) = self.opts.size;
        let attrs = Window::default_attributes()
            .with_title("asplat")
            .with_inner_size(winit::dpi::PhysicalSize::new(w.max(64), h.max(64)));
        let window = Arc::new(
            el.create_window(attrs)
                .map_err(|e| format!("cannot open a window: {e}"))?,
        );
        let instance = wgpu::Instance::new(asplat_gpu::context::instance_descriptor());
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| format!("cannot draw into the window: {e}"))?;
        let ctx = GpuContext::with_instance(instance, AdapterChoice::Any, Some(&surface))
            .map_err(|e| e.to_string())?;
        let caps = surface.get_capabilities(&ctx.adapter);
        // a non-sRGB format shows the same bytes the CPU renderer writes
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or("the window offers no surface format")?;
        let size = window.inner_size();
        let can_copy = caps.usages.contains(wgpu::TextureUsages::COPY_DST);
        let config = wgpu::SurfaceConfiguration {
            usage: if can_copy {
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_DST
            } else {
                wgpu::TextureUsages::RENDER_ATTACHMENT
            },
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoNoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes[0],
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&ctx.device, &config);
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(ctx.device.limits().max_texture_dimension_2d as usize),
        );
        let egui_renderer = egui_wgpu::Renderer::new(
            &ctx.device,
            format,
            egui_wgpu::RendererOptions {
                depth_stencil_format: None,
                msaa_samples: 1,
                ..Default::default()
            },
        );
        self.message = format!("adapter: {}", ctx.describe());
        self.gfx = Some(Gfx {
            window,
            surface,
            config,
            ctx: Arc::new(ctx),
            egui_ctx,
            egui_state,
            egui_renderer,
            scene: None,
            can_copy,
        });
        Ok(())
    }

    fn open(&mut self, path: PathBuf) {
        let progress = Arc::new(LoadProgress::default());
        let (tx, rx) = channel();
        let loader = self.loader.clone();
        let (p, pr) = (path.clone(), progress.clone());
        std::thread::spawn(move || {
            let _ = tx.send(loader(&p, pr.as_ref()));
        });
        self.loading = Some(Loading {
            path,
            progress,
            result: rx,
        });
    }

    /// Picks up a finished background load.
    fn poll_loading(&mut self) {
        let Some(l) = &self.loading else { return };
        let res = match l.result.try_recv() {
            Ok(r) => r,
            Err(std::sync::mpsc::TryRecvError::Empty) => return,
            Err(_) => Err("the loader stopped".into()),
        };
        let path = l.path.clone();
        self.loading = None;
        let Some(gfx) = &self.gfx else { return };
        match res.and_then(|set| {
            let bbox = set.frame_bbox();
            GpuRenderer::new(gfx.ctx.clone(), &set)
                .map(|r| (r, bbox))
                .map_err(|e| e.to_string())
        }) {
            Ok((renderer, bbox)) => {
                let name = path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let up = self.opts.up.unwrap_or(UpAxis::Y);
                self.message = format!("opened {}", path.display());
                gfx.window.set_title(&format!("asplat: {name}"));
                self.model = Some(Model {
                    name,
                    renderer,
                    orbit: Orbit::new(bbox, up),
                });
                self.frames_with_model = 0;
                self.generation += 1;
            }
            Err(e) => {
                self.message = format!("{}: {e}", path.display());
                eprintln!("asplat view: {}", self.message);
                if self.opts.quit_after_screenshot {
                    // scripted: a file that does not open is a failure
                    self.error = Some(self.message.clone());
                }
            }
        }
    }

    fn config(&self) -> RenderConfig {
        RenderConfig {
            delta: (!self.auto_delta).then_some(self.delta),
            ..self.cfg
        }
    }

    fn overlays(&self) -> Overlays {
        Overlays {
            outlines: self.over.outlines,
            normal_len: if self.show_normals { 1.0 } else { 0.0 },
        }
    }

    fn screenshot(&mut self, path: Option<PathBuf>) -> Result<PathBuf, String> {
        let Some(gfx) = &self.gfx else {
            return Err("no window".into());
        };
        let (w, h) = (gfx.config.width, gfx.config.height);
        let Some(cam) = self.model.as_ref().map(|m| m.orbit.camera(w, h)) else {
            return Err("nothing to take a screenshot of".into());
        };
        let (cfg, over) = (self.config(), self.overlays());
        let Some(m) = &mut self.model else {
            return Err("nothing to take a screenshot of".into());
        };
        let rgb = m
            .renderer
            .snapshot(&cam, &cfg, &over)
            .map_err(|e| e.to_string())?;
        self.shots += 1;
        let path = path.unwrap_or_else(|| {
            PathBuf::from(format!(
                "asplat-{}-{:03}.png",
                m.name.split('.').next().unwrap_or("shot"),
                self.shots
            ))
        });
        asplat_io::write_png(&path, w, h, &rgb).map_err(|e| e.to_string())?;
        Ok(path)
    }

    fn panel(&mut self, ctx: &egui::Context, shot: &mut bool, reset: &mut bool) {
        egui::Window::new("asplat")
            .default_pos([10.0, 10.0])
            .resizable(false)
            .show(ctx, |ui| {
                if let Some(m) = &self.model {
                    ui.label(format!(
                        "{}: {} splats, degree {}",
                        m.name,
                        m.renderer.len(),
                        m.renderer.degree()
                    ));
                } else if self.loading.is_none() {
                    ui.label("drop a splat file, point cloud or mesh here");
                }
                if let Some(l) = &self.loading {
                    let total = l.progress.total.load(Ordering::Relaxed);
                    let done = l.progress.done.load(Ordering::Relaxed);
                    let stage = l.progress.stage.lock().expect("stage lock").clone();
                    ui.label(format!("loading {}", l.path.display()));
                    let bar = if total > 0 {
                        egui::ProgressBar::new(done as f32 / total as f32)
                    } else {
                        egui::ProgressBar::new(0.0).animate(true)
                    };
                    ui.add(bar.text(if stage.is_empty() {
                        "reading".into()
                    } else {
                        stage
                    }));
                }
                if !self.frame_times.is_empty() {
                    let mut v: Vec<f32> = self.frame_times.iter().copied().collect();
                    v.sort_by(f32::total_cmp);
                    let med = v[v.len() / 2];
                    ui.label(format!(
                        "{:.1} fps, {:.2} ms per traced frame (median of {})",
                        1e3 / med,
                        med,
                        v.len()
                    ));
                }
                ui.checkbox(&mut self.continuous, "trace every frame (timing)");
                ui.separator();
                ui.checkbox(&mut self.cfg.blend, "blend overlapping splats (B)");
                ui.checkbox(&mut self.over.outlines, "splat outlines (O)");
                ui.checkbox(&mut self.show_normals, "normals (N)");
                ui.checkbox(&mut self.cfg.cull_back, "cull back faces");
                ui.add(
                    egui::Slider::new(&mut self.cfg.blend_width, 0.1..=2.0)
                        .text("blend width σ (radii)"),
                );
                ui.checkbox(&mut self.auto_delta, "δ from the data");
                if self.auto_delta {
                    if let (Some(m), Some(g)) = (&self.model, &self.gfx) {
                        let cam = m.orbit.camera(g.config.width, g.config.height);
                        self.delta = m.renderer.delta(&cam, &self.cfg);
                    }
                }
                ui.add_enabled(
                    !self.auto_delta,
                    egui::Slider::new(&mut self.delta, 1e-5..=0.1)
                        .logarithmic(true)
                        .text("depth offset δ"),
                );
                ui.horizontal(|ui| {
                    if ui.button("reset view (R)").clicked() {
                        *reset = true;
                    }
                    if ui.button("screenshot (S)").clicked() {
                        *shot = true;
                    }
                });
                ui.label("drag: orbit · right/shift drag: pan · wheel: zoom");
                if !self.message.is_empty() {
                    ui.small(&self.message);
                }
            });
    }

    fn redraw(&mut self, el: &ActiveEventLoop) {
        self.poll_loading();
        let now = Instant::now();
        let interval = self
            .last_frame
            .replace(now)
            .map(|t| (now - t).as_secs_f32() * 1e3);
        let (mut shot, mut reset) = (false, false);
        let egui_ctx = self
            .gfx
            .as_ref()
            .expect("redraw comes after resume")
            .egui_ctx
            .clone();
        let raw = {
            let g = self.gfx.as_mut().expect("redraw comes after resume");
            g.egui_state.take_egui_input(&g.window)
        };
        let out = egui_ctx.run_pass(raw, |ctx| self.panel(ctx, &mut shot, &mut reset));
        let egui_wants_more = out
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay.is_zero());
        if reset {
            if let Some(m) = &mut self.model {
                m.orbit.reset();
            }
        }
        let cfg = self.config();
        let over = self.overlays();
        let gfx = self.gfx.as_mut().expect("redraw comes after resume");
        gfx.egui_state
            .handle_platform_output(&gfx.window, out.platform_output);
        let Some(frame) = gfx.acquire() else {
            return;
        };
        let view = frame.texture.create_view(&Default::default());
        let mut enc = gfx.ctx.device.create_command_encoder(&Default::default());
        let traced_ms = match &mut self.model {
            Some(m) => {
                let (w, h) = (gfx.config.width, gfx.config.height);
                let key = (m.orbit, cfg, over, (w, h), self.generation);
                let dirty = self.continuous || self.last_scene != Some(key);
                let traced = gfx.trace(
                    m,
                    &cfg,
                    &over,
                    &mut enc,
                    &frame,
                    &view,
                    dirty || self.last_scene.is_none(),
                );
                match traced {
                    Traced::Copied(ms) => {
                        if ms.is_some() {
                            self.last_scene = Some(key);
                        }
                        ms
                    }
                    Traced::Direct => interval,
                }
            }
            None => None,
        };
        if let Some(ms) = traced_ms {
            self.frame_times.push_back(ms);
            if self.frame_times.len() > 60 {
                self.frame_times.pop_front();
            }
        }
        gfx.paint_panel(
            &mut enc,
            &view,
            out.shapes,
            &out.textures_delta,
            out.pixels_per_point,
            self.model.is_some(),
        );
        gfx.ctx.queue.submit([enc.finish()]);
        gfx.window.pre_present_notify();
        gfx.ctx.queue.present(frame);
        if egui_wants_more {
            gfx.window.request_redraw();
        }
        if self.model.is_some() {
            self.frames_with_model += 1;
        }
        self.take_screenshots(el, shot);
    }

    /// The panel's screenshot button, and the scripted screenshot once a
    /// few frames of the model are up.
    fn take_screenshots(&mut self, el: &ActiveEventLoop, shot: bool) {
        let scripted = self.opts.screenshot.is_some() && self.frames_with_model == 3;
        if !(shot || scripted) {
            return;
        }
        let target = if scripted {
            self.opts.screenshot.clone()
        } else {
            None
        };
        match self.screenshot(target) {
            Ok(p) => {
                self.message = format!("screenshot: {}", p.display());
                eprintln!("asplat view: {}", self.message);
            }
            Err(e) => {
                self.message = format!("screenshot failed: {e}");
                eprintln!("asplat view: {}", self.message);
                if scripted {
                    self.error = Some(self.message.clone());
                }
            }
        }
        if scripted && self.opts.quit_after_screenshot {
            el.exit();
        }
    }
}

/// How the model reached this frame.
enum Traced {
    /// Traced into the kept scene texture (Some(ms); always after a
    /// resize) or reused from it (None), then copied.
    Copied(Option<f32>),
    /// Traced straight into the frame (the surface takes no copies).
    Direct,
}

impl Gfx {
    /// The surface's next texture; None (and a redraw asked) when the
    /// surface must be reconfigured or failed.
    fn acquire(&mut self) -> Option<wgpu::SurfaceTexture> {
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => Some(f),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.ctx.device, &self.config);
                self.window.request_redraw();
                None
            }
            other => {
                eprintln!("asplat view: surface: {other:?}");
                self.window.request_redraw();
                None
            }
        }
    }

    /// Draws the model: traced again only when `dirty` (into a kept
    /// texture that later frames copy), or straight into the frame where
    /// the surface takes no copies.
    #[allow(clippy::too_many_arguments)]
    fn trace(
        &mut self,
        m: &mut Model,
        cfg: &RenderConfig,
        over: &Overlays,
        enc: &mut wgpu::CommandEncoder,
        frame: &wgpu::SurfaceTexture,
        view: &wgpu::TextureView,
        dirty: bool,
    ) -> Traced {
        let (w, h) = (self.config.width, self.config.height);
        let cam = m.orbit.camera(w, h);
        let device = &self.ctx.device;
        if !self.can_copy {
            m.renderer
                .encode_to_view(enc, &cam, cfg, over, view, self.config.format);
            return Traced::Direct;
        }
        let resized = self
            .scene
            .as_ref()
            .is_none_or(|t| (t.width(), t.height()) != (w, h));
        if resized {
            self.scene = Some(asplat_gpu::renderer::texture_2d(
                device,
                "scene",
                (w, h),
                self.config.format,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            ));
        }
        let scene = self.scene.as_ref().expect("made above");
        let mut traced = None;
        if dirty || resized {
            // trace on its own submission, timed to its completion
            let t0 = Instant::now();
            let mut e = device.create_command_encoder(&Default::default());
            let sv = scene.create_view(&Default::default());
            m.renderer
                .encode_to_view(&mut e, &cam, cfg, over, &sv, self.config.format);
            self.ctx.queue.submit([e.finish()]);
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
            traced = Some(t0.elapsed().as_secs_f32() * 1e3);
        }
        enc.copy_texture_to_texture(
            scene.as_image_copy(),
            frame.texture.as_image_copy(),
            scene.size(),
        );
        Traced::Copied(traced)
    }

    /// The egui panel over the frame (over a cleared background when no
    /// model is shown).
    fn paint_panel(
        &mut self,
        enc: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        shapes: Vec<egui::epaint::ClippedShape>,
        textures: &egui::TexturesDelta,
        pixels_per_point: f32,
        has_model: bool,
    ) {
        let (device, queue) = (&self.ctx.device, &self.ctx.queue);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point,
        };
        let jobs = self.egui_ctx.tessellate(shapes, pixels_per_point);
        for (id, deltas) in &textures.set {
            for delta in deltas {
                self.egui_renderer.update_texture(device, queue, *id, delta);
            }
        }
        self.egui_renderer
            .update_buffers(device, queue, enc, &jobs, &screen);
        {
            let load = if has_model {
                wgpu::LoadOp::Load
            } else {
                wgpu::LoadOp::Clear(wgpu::Color {
                    r: 0.09,
                    g: 0.1,
                    b: 0.12,
                    a: 1.0,
                })
            };
            let mut pass = enc
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("egui"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load,
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            self.egui_renderer.render(&mut pass, &jobs, &screen);
        }
        for id in &textures.free {
            self.egui_renderer.free_texture(id);
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        if let Err(e) = self.start_gfx(el) {
            self.error = Some(e);
            el.exit();
            return;
        }
        if let Some(f) = self.opts.file.clone() {
            self.open(f);
        }
        if let Some(g) = &self.gfx {
            g.window.request_redraw();
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gfx) = &mut self.gfx else { return };
        let resp = gfx.egui_state.on_window_event(&gfx.window, &event);
        if !matches!(event, WindowEvent::RedrawRequested) {
            gfx.window.request_redraw();
        }
        match &event {
            WindowEvent::CloseRequested => {
                el.exit();
                return;
            }
            WindowEvent::Resized(size) => {
                gfx.config.width = size.width.max(1);
                gfx.config.height = size.height.max(1);
                gfx.surface.configure(&gfx.ctx.device, &gfx.config);
                return;
            }
            WindowEvent::RedrawRequested => {
                self.redraw(el);
                return;
            }
            WindowEvent::DroppedFile(p) => {
                self.open(p.clone());
                return;
            }
            WindowEvent::ModifiersChanged(m) => {
                self.shift = m.state().shift_key();
            }
            _ => {}
        }
        if resp.consumed {
            return;
        }
        let (w, h) = (gfx.config.width, gfx.config.height);
        match event {
            WindowEvent::MouseInput { state, button, .. } => {
                self.drag = match (state, button) {
                    (ElementState::Pressed, MouseButton::Left) if self.shift => Drag::Pan,
                    (ElementState::Pressed, MouseButton::Left) => Drag::Orbit,
                    (ElementState::Pressed, MouseButton::Right | MouseButton::Middle) => Drag::Pan,
                    (ElementState::Released, _) => Drag::None,
                    _ => self.drag,
                };
            }
            WindowEvent::CursorMoved { position, .. } => {
                let p = (position.x as f32, position.y as f32);
                if let (Some(c), Some(m)) = (self.cursor, &mut self.model) {
                    let (dx, dy) = (p.0 - c.0, p.1 - c.1);
                    match self.drag {
                        Drag::Orbit => m.orbit.rotate(dx, dy),
                        Drag::Pan => m.orbit.pan_by(dx, dy, w, h),
                        Drag::None => {}
                    }
                }
                self.cursor = Some(p);
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                if let Some(m) = &mut self.model {
                    m.orbit.zoom(steps);
                }
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                match event.logical_key.as_ref() {
                    Key::Named(NamedKey::Escape) => el.exit(),
                    Key::Named(NamedKey::F12) => self.screenshot_key(),
                    Key::Character(c) => match c.to_ascii_lowercase().as_str() {
                        "q" => el.exit(),
                        "r" => {
                            if let Some(m) = &mut self.model {
                                m.orbit.reset();
                            }
                        }
                        "s" => self.screenshot_key(),
                        "b" => self.cfg.blend = !self.cfg.blend,
                        "o" => self.over.outlines = !self.over.outlines,
                        "n" => self.show_normals = !self.show_normals,
                        _ => {}
                    },
                    _ => {}
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, el: &ActiveEventLoop) {
        // redraw continuously only while something moves by itself: a load
        // (its progress bar), timing mode, or a scripted screenshot;
        // otherwise wait for input, which requests a redraw
        let busy = self.loading.is_some()
            || self.continuous
            || (self.opts.screenshot.is_some() && self.frames_with_model < 4);
        if busy {
            if let Some(g) = &self.gfx {
                g.window.request_redraw();
            }
            el.set_control_flow(ControlFlow::WaitUntil(
                Instant::now() + Duration::from_millis(5),
            ));
        } else {
            el.set_control_flow(ControlFlow::Wait);
        }
    }
}

impl App {
    fn screenshot_key(&mut self) {
        self.message = match self.screenshot(None) {
            Ok(p) => format!("screenshot: {}", p.display()),
            Err(e) => format!("screenshot failed: {e}"),
        };
        eprintln!("asplat view: {}", self.message);
    }
}

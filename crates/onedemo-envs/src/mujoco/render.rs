//! Offscreen pictures of a MuJoCo model with MuJoCo's own renderer
//! (`mjv_updateScene` → `mjr_render` → `mjr_readPixels`, issue 30), on a
//! headless OpenGL context from EGL — Mesa's software rasteriser
//! (llvmpipe) on the surfaceless platform, so it needs no display and no GPU,
//! like Gymnasium's `MUJOCO_GL=egl`.
//!
//! libEGL is opened at run time (`libEGL.so.1`, Debian's `libegl1` with
//! `libegl-mesa0`), not linked: a build with the `mujoco` feature needs no
//! GL package, and a machine without one gets a typed error saying what to
//! install. It is opened `RTLD_GLOBAL` because MuJoCo's GL loader finds
//! `eglGetProcAddress` among the process's global symbols.
//!
//! A renderer draws a private copy of the model (brighter headlight, the
//! offscreen buffer sized to the frame, geoms coloured) and of the data, so
//! rendering never touches the simulation's own state.

use super::sim::Sim;
use onedemo_core::render::{Camera, Frame, RenderError, RenderSpec};
use onedemo_mujoco_sys as sys;
use std::ffi::{CString, c_void};
use std::ptr::NonNull;
use std::sync::OnceLock;

/// How an env wants to be seen from its default camera.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Viewpoint {
    /// The body whose x position the camera follows (`None`: a fixed point
    /// of view).
    pub track: Option<&'static str>,
    /// The point looked at (a tracking camera replaces its x with the
    /// body's: a side view that keeps a hopper in the frame at a steady
    /// height, as Gymnasium's tracking camera).
    pub lookat: [f64; 3],
    /// Distance from the point looked at, m.
    pub distance: f64,
    /// Azimuth, degrees (90: looking along +y).
    pub azimuth: f64,
    /// Elevation, degrees (negative: from above).
    pub elevation: f64,
    /// Bodies drawn in the object colour (what is pushed, picked, reached).
    pub objects: &'static [&'static str],
}

/// A sphere drawn into the scene that the model does not contain (a goal
/// that lives only in the env, e.g. Sawyer's).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Marker {
    /// Centre, m.
    pub pos: [f64; 3],
    /// Radius, m.
    pub radius: f64,
    /// Colour and opacity.
    pub rgba: [f32; 4],
}

// EGL's constants (EGL/egl.h, EGL/eglext.h).
const EGL_NONE: i32 = 0x3038;
const EGL_RED_SIZE: i32 = 0x3024;
const EGL_GREEN_SIZE: i32 = 0x3023;
const EGL_BLUE_SIZE: i32 = 0x3022;
const EGL_ALPHA_SIZE: i32 = 0x3021;
const EGL_DEPTH_SIZE: i32 = 0x3025;
const EGL_STENCIL_SIZE: i32 = 0x3026;
const EGL_SURFACE_TYPE: i32 = 0x3033;
const EGL_PBUFFER_BIT: i32 = 0x0001;
const EGL_RENDERABLE_TYPE: i32 = 0x3040;
const EGL_OPENGL_BIT: i32 = 0x0008;
const EGL_OPENGL_API: u32 = 0x30A2;
const EGL_PLATFORM_SURFACELESS_MESA: u32 = 0x31DD;

type Display = *mut c_void;
type Config = *mut c_void;
type Context = *mut c_void;

/// The EGL entry points used, and the one display of the process.
struct Egl {
    // Kept open for the process: the function pointers point into it.
    _lib: libloading::os::unix::Library,
    display: Display,
    config: Config,
    create_context: unsafe extern "C" fn(Display, Config, Context, *const i32) -> Context,
    make_current: unsafe extern "C" fn(Display, *mut c_void, *mut c_void, Context) -> u32,
    destroy_context: unsafe extern "C" fn(Display, Context) -> u32,
    get_error: unsafe extern "C" fn() -> i32,
}

// SAFETY: the display handle and config are process-wide EGL objects, valid
// from any thread; the function pointers are plain code addresses.
unsafe impl Send for Egl {}
// SAFETY: as above; EGL's display-level calls are thread-safe.
unsafe impl Sync for Egl {}

const INSTALL: &str =
    "install Debian's libegl1 and libegl-mesa0 (apt-get install libegl1 libegl-mesa0)";

/// The process's EGL, opened once; the error says what is missing.
fn egl() -> Result<&'static Egl, String> {
    static EGL: OnceLock<Result<Egl, String>> = OnceLock::new();
    EGL.get_or_init(open_egl).as_ref().map_err(Clone::clone)
}

fn open_egl() -> Result<Egl, String> {
    use libloading::os::unix::{Library, RTLD_GLOBAL, RTLD_NOW};
    // SAFETY: libEGL's initialisers have no preconditions.
    let lib = unsafe { Library::open(Some("libEGL.so.1"), RTLD_NOW | RTLD_GLOBAL) }
        .map_err(|e| format!("cannot open libEGL.so.1 ({e}): {INSTALL}"))?;
    macro_rules! sym {
        ($name:literal, $ty:ty) => {{
            // SAFETY: the symbol is EGL 1.4's function of this signature.
            let s: libloading::os::unix::Symbol<$ty> = unsafe { lib.get($name) }
                .map_err(|e| format!("libEGL.so.1 lacks {}: {e}", stringify!($name)))?;
            *s
        }};
    }
    let get_proc: unsafe extern "C" fn(*const i8) -> *mut c_void = sym!(
        b"eglGetProcAddress\0",
        unsafe extern "C" fn(*const i8) -> *mut c_void
    );
    let get_display: unsafe extern "C" fn(*mut c_void) -> Display = sym!(
        b"eglGetDisplay\0",
        unsafe extern "C" fn(*mut c_void) -> Display
    );
    let initialize: unsafe extern "C" fn(Display, *mut i32, *mut i32) -> u32 = sym!(
        b"eglInitialize\0",
        unsafe extern "C" fn(Display, *mut i32, *mut i32) -> u32
    );
    let choose_config: unsafe extern "C" fn(
        Display,
        *const i32,
        *mut Config,
        i32,
        *mut i32,
    ) -> u32 = sym!(
        b"eglChooseConfig\0",
        unsafe extern "C" fn(Display, *const i32, *mut Config, i32, *mut i32) -> u32
    );
    let bind_api: unsafe extern "C" fn(u32) -> u32 =
        sym!(b"eglBindAPI\0", unsafe extern "C" fn(u32) -> u32);
    let get_error: unsafe extern "C" fn() -> i32 =
        sym!(b"eglGetError\0", unsafe extern "C" fn() -> i32);
    // The surfaceless platform needs no display server; plain
    // eglGetDisplay is the fallback for an EGL without the extension.
    // SAFETY: a NUL-terminated name; the result is NULL or the function.
    let platform = unsafe { get_proc(c"eglGetPlatformDisplayEXT".as_ptr()) };
    // SAFETY: the calls below follow EGL 1.4/1.5; every pointer passed is
    // valid for the call, attribute lists end with EGL_NONE.
    unsafe {
        let display = if platform.is_null() {
            get_display(std::ptr::null_mut())
        } else {
            let f: unsafe extern "C" fn(u32, *mut c_void, *const i32) -> Display =
                std::mem::transmute(platform);
            f(
                EGL_PLATFORM_SURFACELESS_MESA,
                std::ptr::null_mut(),
                std::ptr::null(),
            )
        };
        if display.is_null() {
            return Err(format!("EGL has no display: {INSTALL}"));
        }
        let (mut major, mut minor) = (0, 0);
        if initialize(display, &mut major, &mut minor) == 0 {
            return Err(format!(
                "eglInitialize failed (error 0x{:x}): {INSTALL}",
                get_error()
            ));
        }
        let attributes = [
            EGL_RED_SIZE,
            8,
            EGL_GREEN_SIZE,
            8,
            EGL_BLUE_SIZE,
            8,
            EGL_ALPHA_SIZE,
            8,
            EGL_DEPTH_SIZE,
            24,
            EGL_STENCIL_SIZE,
            8,
            EGL_SURFACE_TYPE,
            EGL_PBUFFER_BIT,
            EGL_RENDERABLE_TYPE,
            EGL_OPENGL_BIT,
            EGL_NONE,
        ];
        let mut config: Config = std::ptr::null_mut();
        let mut found = 0;
        if choose_config(display, attributes.as_ptr(), &mut config, 1, &mut found) == 0 || found < 1
        {
            return Err(format!(
                "EGL offers no RGBA8 + depth OpenGL configuration (error 0x{:x})",
                get_error()
            ));
        }
        if bind_api(EGL_OPENGL_API) == 0 {
            return Err(format!(
                "EGL cannot bind desktop OpenGL (error 0x{:x})",
                get_error()
            ));
        }
        Ok(Egl {
            display,
            config,
            create_context: *lib.get(b"eglCreateContext\0").map_err(|e| e.to_string())?,
            make_current: *lib.get(b"eglMakeCurrent\0").map_err(|e| e.to_string())?,
            destroy_context: *lib.get(b"eglDestroyContext\0").map_err(|e| e.to_string())?,
            get_error,
            _lib: lib,
        })
    }
}

/// One GL context with MuJoCo's scene and render context for one model.
pub(crate) struct Renderer {
    egl: &'static Egl,
    context: Context,
    model: NonNull<sys::mjModel>,
    data: NonNull<sys::mjData>,
    scene: Box<sys::mjvScene>,
    con: Box<sys::mjrContext>,
    option: sys::mjvOption,
    /// The offscreen buffer's size: frames up to this size are drawn.
    width: u32,
    height: u32,
}

// SAFETY: the renderer owns its context, model copy, data copy, scene and
// render context exclusively; the context is made current on the calling
// thread for each frame and released after it, so it may move threads.
unsafe impl Send for Renderer {}

/// The floor's colour, and the robot's and objects' (Wong's palette, as the
/// planar pictures).
const FLOOR_RGBA: [f32; 4] = [0.86, 0.87, 0.85, 1.0];
/// Fixed furniture (geoms of the world body that are not the floor: a table).
const FIXED_RGBA: [f32; 4] = [0.72, 0.68, 0.62, 1.0];
/// Where nothing is drawn (MuJoCo clears to black; a sky reads better).
const SKY: [u8; 3] = [206, 222, 236];
const BODY_RGBA: [f32; 4] = [0.0, 0.447, 0.698, 1.0];
const OBJECT_RGBA: [f32; 4] = [0.902, 0.624, 0.0, 1.0];
/// MuJoCo's default geom colour: geoms the model left uncoloured.
const DEFAULT_RGBA: [f32; 4] = [0.5, 0.5, 0.5, 1.0];

impl Renderer {
    /// A renderer for `sim`'s model with an offscreen buffer of at least
    /// `width × height`.
    fn new(sim: &Sim, width: u32, height: u32, view: &Viewpoint) -> Result<Self, String> {
        let egl = egl()?;
        // SAFETY: valid display and config from `egl()`; the attribute
        // list is empty (NULL) — any OpenGL version MuJoCo's loader accepts.
        let context = unsafe {
            (egl.create_context)(
                egl.display,
                egl.config,
                std::ptr::null_mut(),
                std::ptr::null(),
            )
        };
        if context.is_null() {
            // SAFETY: no arguments.
            let code = unsafe { (egl.get_error)() };
            return Err(format!("eglCreateContext failed (error 0x{code:x})"));
        }
        let current = Current::make(egl, context)?;
        let (src_model, _) = sim.raw_parts();
        // SAFETY: src_model is a valid compiled model; mj_copyModel with a
        // NULL destination allocates a copy (NULL on failure).
        let model = NonNull::new(unsafe { sys::mj_copyModel(std::ptr::null_mut(), src_model) })
            .ok_or("could not copy the model for rendering")?;
        // SAFETY: model is ours; mj_makeData returns NULL on failure.
        let data = match NonNull::new(unsafe { sys::mj_makeData(model.as_ptr()) }) {
            Some(d) => d,
            None => {
                // SAFETY: ours, unused elsewhere.
                unsafe { sys::mj_deleteModel(model.as_ptr()) };
                return Err("could not allocate data for rendering".into());
            }
        };
        // SAFETY: model is a valid, exclusively owned copy; geom arrays hold
        // ngeom entries (4 floats of rgba, one type and one body each), body
        // names are resolved through mj_name2id on the same model.
        unsafe {
            let m = &mut *model.as_ptr();
            m.vis.global.offwidth = width as i32;
            m.vis.global.offheight = height as i32;
            m.vis.headlight.ambient = [0.45, 0.45, 0.45];
            m.vis.headlight.diffuse = [0.7, 0.7, 0.7];
            m.vis.headlight.specular = [0.1, 0.1, 0.1];
            let objects: Vec<i32> = view
                .objects
                .iter()
                .filter_map(|n| CString::new(*n).ok())
                .map(|n| sys::mj_name2id(m, sys::mjtObj__mjOBJ_BODY as i32, n.as_ptr()))
                .filter(|id| *id >= 0)
                .collect();
            for g in 0..m.ngeom as usize {
                let rgba = std::slice::from_raw_parts_mut(m.geom_rgba.add(4 * g), 4);
                let body = *m.geom_bodyid.add(g);
                if *m.geom_type.add(g) == sys::mjtGeom__mjGEOM_PLANE as i32 {
                    rgba.copy_from_slice(&FLOOR_RGBA);
                } else if body == 0 {
                    rgba.copy_from_slice(&FIXED_RGBA);
                } else if objects.contains(&body) {
                    rgba.copy_from_slice(&OBJECT_RGBA);
                } else if rgba == DEFAULT_RGBA {
                    rgba.copy_from_slice(&BODY_RGBA);
                }
            }
        }
        // SAFETY: mjvScene and mjrContext are plain C structs for which all
        // zero bytes are valid; the mjv/mjr defaults and constructors below
        // initialise them for `model` with the GL context current.
        let (scene, con, option) = unsafe {
            let mut scene: Box<sys::mjvScene> = Box::new_zeroed().assume_init();
            let mut con: Box<sys::mjrContext> = Box::new_zeroed().assume_init();
            let mut option = sys::mjvOption::default();
            sys::mjv_defaultScene(scene.as_mut());
            sys::mjv_makeScene(model.as_ptr(), scene.as_mut(), 2000);
            sys::mjv_defaultOption(&mut option);
            sys::mjr_defaultContext(con.as_mut());
            sys::mjr_makeContext(
                model.as_ptr(),
                con.as_mut(),
                sys::mjtFontScale__mjFONTSCALE_100 as i32,
            );
            sys::mjr_setBuffer(sys::mjtFramebuffer__mjFB_OFFSCREEN as i32, con.as_mut());
            (scene, con, option)
        };
        // The buffer MuJoCo actually made (it can refuse a size).
        let (w, h, buffer) = (con.offWidth, con.offHeight, con.currentBuffer);
        drop(current);
        let renderer = Self {
            egl,
            context,
            model,
            data,
            scene,
            con,
            option,
            width: w.max(0) as u32,
            height: h.max(0) as u32,
        };
        if w < width as i32
            || h < height as i32
            || buffer != sys::mjtFramebuffer__mjFB_OFFSCREEN as i32
        {
            return Err(format!(
                "MuJoCo made a {w}×{h} offscreen buffer for a {width}×{height} frame"
            ));
        }
        Ok(renderer)
    }

    /// Draws `sim`'s current state from `camera`.
    fn draw(
        &mut self,
        sim: &Sim,
        spec: &RenderSpec,
        camera: sys::mjvCamera,
        markers: &[Marker],
    ) -> Result<Frame, String> {
        let _current = Current::make(self.egl, self.context)?;
        let (_, src_data) = sim.raw_parts();
        let (w, h) = (spec.width, spec.height);
        let mut rgb = vec![0u8; w as usize * h as usize * 3];
        let mut depth = vec![0f32; w as usize * h as usize];
        let mut camera = camera;
        // SAFETY: model/data are our copies of the same model as `sim`'s,
        // so mj_copyData copies between equally sized buffers; the scene and
        // context were made for this model with this GL context, which is
        // current; the viewport lies inside the offscreen buffer (checked at
        // construction and by `fits`); rgb holds w·h·3 bytes.
        unsafe {
            sys::mj_copyData(self.data.as_ptr(), self.model.as_ptr(), src_data);
            sys::mjv_updateScene(
                self.model.as_ptr(),
                self.data.as_ptr(),
                &self.option,
                std::ptr::null(),
                &mut camera,
                sys::mjtCatBit__mjCAT_ALL as i32,
                self.scene.as_mut(),
            );
            for mk in markers {
                let scn = self.scene.as_mut();
                if scn.ngeom >= scn.maxgeom {
                    break;
                }
                let g = scn.geoms.add(scn.ngeom as usize);
                let size = [mk.radius, mk.radius, mk.radius];
                sys::mjv_initGeom(
                    g,
                    sys::mjtGeom__mjGEOM_SPHERE as i32,
                    size.as_ptr(),
                    mk.pos.as_ptr(),
                    std::ptr::null(),
                    mk.rgba.as_ptr(),
                );
                (*g).category = sys::mjtCatBit__mjCAT_DECOR as i32;
                scn.ngeom += 1;
            }
            let viewport = sys::mjrRect {
                left: 0,
                bottom: 0,
                width: w as i32,
                height: h as i32,
            };
            sys::mjr_render(viewport, self.scene.as_mut(), self.con.as_ref());
            sys::mjr_readPixels(
                rgb.as_mut_ptr(),
                depth.as_mut_ptr(),
                viewport,
                self.con.as_ref(),
            );
        }
        // Depth 1 is the far plane: nothing was drawn there.
        for (px, d) in rgb.chunks_exact_mut(3).zip(&depth) {
            if *d >= 1.0 {
                px.copy_from_slice(&SKY);
            }
        }
        // OpenGL's rows run bottom to top; a Frame's top to bottom.
        let row = w as usize * 3;
        let mut flipped = vec![0u8; rgb.len()];
        for (y, src) in rgb.chunks_exact(row).enumerate() {
            let dst = (h as usize - 1 - y) * row;
            flipped[dst..dst + row].copy_from_slice(src);
        }
        Ok(Frame {
            width: w,
            height: h,
            rgb: flipped,
        })
    }

    fn fits(&self, spec: &RenderSpec) -> bool {
        spec.width <= self.width && spec.height <= self.height
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        let current = Current::make(self.egl, self.context);
        // SAFETY: everything below is ours and freed once; the GL objects
        // of the render context are freed with its context current.
        unsafe {
            if current.is_ok() {
                sys::mjr_freeContext(self.con.as_mut());
            }
            sys::mjv_freeScene(self.scene.as_mut());
            sys::mj_deleteData(self.data.as_ptr());
            sys::mj_deleteModel(self.model.as_ptr());
        }
        drop(current);
        // SAFETY: released above (Current's drop), so it can be destroyed.
        unsafe { (self.egl.destroy_context)(self.egl.display, self.context) };
    }
}

/// A context made current on this thread, released on drop.
struct Current {
    egl: &'static Egl,
}

impl Current {
    fn make(egl: &'static Egl, context: Context) -> Result<Self, String> {
        // SAFETY: a valid display and context; surfaceless (no draw/read
        // surface): MuJoCo renders into its own offscreen framebuffer.
        let ok = unsafe {
            (egl.make_current)(
                egl.display,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                context,
            )
        };
        if ok == 0 {
            // SAFETY: no arguments.
            let code = unsafe { (egl.get_error)() };
            return Err(format!("eglMakeCurrent failed (error 0x{code:x})"));
        }
        Ok(Self { egl })
    }
}

impl Drop for Current {
    fn drop(&mut self) {
        // SAFETY: releases whatever is current on this thread.
        unsafe {
            (self.egl.make_current)(
                self.egl.display,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
            )
        };
    }
}

/// The renderer a [`Sim`] keeps, made on the first frame and remade when a
/// larger frame is asked for.
#[derive(Default)]
pub(crate) struct RenderSlot(std::sync::Mutex<Option<Renderer>>);

impl std::fmt::Debug for RenderSlot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("RenderSlot")
    }
}

/// Renders `sim` as env `env` sees it: `spec`'s camera (the default is
/// `view`), with `markers` added to the scene; `NotReset` unless the env
/// was `reset` (its `EpisodeClock::was_reset`).
pub(crate) fn render(
    sim: &Sim,
    env: &str,
    reset: bool,
    spec: &RenderSpec,
    view: &Viewpoint,
    markers: &[Marker],
) -> Result<Frame, RenderError> {
    if !reset {
        return Err(RenderError::NotReset {
            env: env.to_string(),
        });
    }
    spec.check()?;
    let backend = |what: String| RenderError::Backend {
        env: env.to_string(),
        what,
    };
    let camera = camera(sim, env, spec, view)?;
    let slot = sim.render_slot();
    let mut guard = slot.0.lock().unwrap_or_else(|p| p.into_inner());
    if !guard.as_ref().is_some_and(|r| r.fits(spec)) {
        *guard = None;
        *guard = Some(Renderer::new(sim, spec.width, spec.height, view).map_err(backend)?);
    }
    let renderer = guard.as_mut().unwrap_or_else(|| unreachable!("set above"));
    renderer.draw(sim, spec, camera, markers).map_err(backend)
}

fn camera(
    sim: &Sim,
    env: &str,
    spec: &RenderSpec,
    view: &Viewpoint,
) -> Result<sys::mjvCamera, RenderError> {
    let mut cam = sys::mjvCamera::default();
    // SAFETY: writes the default free camera into `cam`.
    unsafe { sys::mjv_defaultCamera(&mut cam) };
    match &spec.camera {
        Camera::Default => {
            cam.lookat = view.lookat;
            cam.distance = view.distance;
            cam.azimuth = view.azimuth;
            cam.elevation = view.elevation;
            cam.type_ = sys::mjtCamera__mjCAMERA_FREE as i32;
            if let Some(body) = view
                .track
                .and_then(|b| sim.id(super::ObjKind::Body, b).ok())
            {
                cam.lookat[0] = sim.body_pos(body)[0];
            }
        }
        Camera::Named(name) => match sim.id(super::ObjKind::Camera, name) {
            Ok(id) => {
                cam.type_ = sys::mjtCamera__mjCAMERA_FIXED as i32;
                cam.fixedcamid = id as i32;
            }
            Err(_) => {
                let mut known = vec!["default".to_string()];
                known.extend(sim.camera_names());
                return Err(RenderError::UnknownCamera {
                    env: env.to_string(),
                    camera: name.clone(),
                    known: known.join(", "),
                });
            }
        },
    }
    Ok(cam)
}

//! A MuJoCo model and its data, with typed errors.

use onedemo_mujoco_sys as sys;
use std::ffi::{CStr, CString};
use std::path::Path;
use std::ptr::NonNull;

/// What MuJoCo reported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MjError {
    /// The library is not the version the bindings were generated from.
    #[error("libmujoco is version {library}, the headers are {header}: reinstall libmujoco-dev")]
    Version {
        /// `mj_version()`.
        library: i32,
        /// `mjVERSION_HEADER`.
        header: u32,
    },
    /// The XML could not be compiled; MuJoCo's own message.
    #[error("MJCF {origin}: {message}")]
    Load {
        /// The file, or `<string>`.
        origin: String,
        /// MuJoCo's error text.
        message: String,
    },
    /// A name not in the model.
    #[error("MJCF has no {kind:?} named `{name}`")]
    UnknownName {
        /// Object kind.
        kind: ObjKind,
        /// The name.
        name: String,
    },
    /// MuJoCo raised a warning during a step (e.g. `BADQACC`: instability).
    #[error("MuJoCo warning {warning} at step {step} (info {info})")]
    Warning {
        /// The warning's name (`mjtWarning` without the prefix).
        warning: &'static str,
        /// Steps taken before the failing one.
        step: u64,
        /// MuJoCo's info field (often the offending index).
        info: i32,
    },
    /// qacc became non-finite.
    #[error("simulation diverged (non-finite qacc) at step {step}")]
    Diverged {
        /// Steps taken before the failing one.
        step: u64,
    },
    /// A control vector of the wrong size or with a non-finite value.
    #[error("control: {0}")]
    Control(String),
    /// A string with an interior NUL byte.
    #[error("string contains a NUL byte")]
    Nul,
}

/// Kinds of named objects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjKind {
    /// A body.
    Body,
    /// A joint.
    Joint,
    /// A geom.
    Geom,
    /// A site.
    Site,
    /// An actuator.
    Actuator,
    /// A camera.
    Camera,
}

impl ObjKind {
    fn code(self) -> i32 {
        (match self {
            ObjKind::Body => sys::mjtObj__mjOBJ_BODY,
            ObjKind::Joint => sys::mjtObj__mjOBJ_JOINT,
            ObjKind::Geom => sys::mjtObj__mjOBJ_GEOM,
            ObjKind::Site => sys::mjtObj__mjOBJ_SITE,
            ObjKind::Actuator => sys::mjtObj__mjOBJ_ACTUATOR,
            ObjKind::Camera => sys::mjtObj__mjOBJ_CAMERA,
        }) as i32
    }
}

const WARNINGS: [&str; 8] = [
    "INERTIA",
    "CONTACTFULL",
    "CNSTRFULL",
    "VGEOMFULL",
    "BADQPOS",
    "BADQVEL",
    "BADQACC",
    "BADCTRL",
];

/// MuJoCo's version string (e.g. "2.2.2").
pub fn version() -> String {
    // SAFETY: mj_versionString returns a pointer to a static NUL-terminated string.
    unsafe { CStr::from_ptr(sys::mj_versionString()) }
        .to_string_lossy()
        .into_owned()
}

/// MuJoCo's warnings reach us as counters in `mjData` (turned into
/// [`MjError::Warning`]); this handler keeps MuJoCo from also printing them
/// and appending to `MUJOCO_LOG.TXT` in the working directory. It does
/// nothing, so it cannot panic across the FFI boundary.
extern "C" fn quiet_warning(_message: *const std::ffi::c_char) {}

static QUIET: std::sync::Once = std::sync::Once::new();

/// Checks that the loaded library matches the headers (and installs the
/// quiet warning handler, once).
pub fn check_version() -> Result<(), MjError> {
    // SAFETY: the handler pointer is written once, before any model exists
    // in this process, behind a Once; MuJoCo only reads it.
    QUIET.call_once(|| unsafe { sys::mju_user_warning = Some(quiet_warning) });
    // SAFETY: a pure query without arguments.
    let library = unsafe { sys::mj_version() };
    if library as u32 != sys::mjVERSION_HEADER {
        return Err(MjError::Version {
            library,
            header: sys::mjVERSION_HEADER,
        });
    }
    Ok(())
}

/// A compiled model and its simulation state; both freed on drop.
pub struct Sim {
    model: NonNull<sys::mjModel>,
    data: NonNull<sys::mjData>,
    steps: u64,
    /// The offscreen renderer, made on the first picture (issue 30).
    renderer: super::render::RenderSlot,
}

// SAFETY: Sim owns its model and data exclusively; MuJoCo keeps no
// thread-local state for them, so moving them to another thread is sound.
unsafe impl Send for Sim {}

impl Sim {
    /// Compiles MJCF text (through MuJoCo's virtual file system, so no file
    /// is written). `name` is how errors refer to it.
    pub fn from_xml_str(xml: &str, name: &str) -> Result<Self, MjError> {
        check_version()?;
        let file = CString::new("model.xml").map_err(|_| MjError::Nul)?;
        let bytes = xml.as_bytes();
        if bytes.contains(&0) {
            return Err(MjError::Nul);
        }
        // MuJoCo 2.2.2's mj_makeEmptyFileVFS calls mju_error, which exits the
        // process, for a size of 0 (found by the `mjcf` fuzz target).
        if bytes.is_empty() {
            return Err(MjError::Load {
                origin: name.into(),
                message: "empty MJCF text".into(),
            });
        }
        // The VFS takes the size as a C int.
        let size = i32::try_from(bytes.len()).map_err(|_| MjError::Load {
            origin: name.into(),
            message: format!("MJCF text of {} bytes is too large", bytes.len()),
        })?;
        // The 2.2.2 mjVFS is ~2 MB: allocated zeroed on the heap, never built
        // on the stack (`Box::default()` would build it there first and
        // overflow a 2 MiB thread stack, e.g. a rayon worker's).
        // SAFETY: mjVFS is plain C data (ints, chars, pointers), for which all
        // zero bytes are a valid value; mj_defaultVFS initialises it below.
        let mut vfs: Box<sys::mjVFS> = unsafe { Box::<sys::mjVFS>::new_zeroed().assume_init() };
        // SAFETY: vfs points to a valid, writable mjVFS for the calls below;
        // the file is created with exactly bytes.len() bytes before copying.
        let model = unsafe {
            sys::mj_defaultVFS(vfs.as_mut());
            if sys::mj_makeEmptyFileVFS(vfs.as_mut(), file.as_ptr(), size) != 0 {
                sys::mj_deleteVFS(vfs.as_mut());
                return Err(MjError::Load {
                    origin: name.into(),
                    message: "virtual file system is full".into(),
                });
            }
            let index = sys::mj_findFileVFS(vfs.as_ref(), file.as_ptr());
            let dst = vfs.filedata[index as usize] as *mut u8;
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), dst, bytes.len());
            let model = load(&file, vfs.as_ref(), name);
            sys::mj_deleteVFS(vfs.as_mut());
            model
        }?;
        Self::with_model(model)
    }

    /// Compiles an MJCF file (relative includes resolve from its directory).
    pub fn from_file(path: &Path) -> Result<Self, MjError> {
        check_version()?;
        let c = CString::new(path.to_string_lossy().as_bytes()).map_err(|_| MjError::Nul)?;
        // SAFETY: a NULL vfs means "read from disk"; c outlives the call.
        let model = unsafe { load(&c, std::ptr::null(), &path.display().to_string()) }?;
        Self::with_model(model)
    }

    fn with_model(model: NonNull<sys::mjModel>) -> Result<Self, MjError> {
        // SAFETY: model is a valid compiled model; mj_makeData returns NULL on failure.
        let data = unsafe { sys::mj_makeData(model.as_ptr()) };
        match NonNull::new(data) {
            Some(data) => Ok(Self {
                model,
                data,
                steps: 0,
                renderer: Default::default(),
            }),
            None => {
                // SAFETY: we own the model and nothing else refers to it.
                unsafe { sys::mj_deleteModel(model.as_ptr()) };
                Err(MjError::Load {
                    origin: "mj_makeData".into(),
                    message: "could not allocate the model's data".into(),
                })
            }
        }
    }

    fn m(&self) -> &sys::mjModel {
        // SAFETY: the model is valid for self's lifetime and never mutated through &self.
        unsafe { self.model.as_ref() }
    }

    fn d(&self) -> &sys::mjData {
        // SAFETY: as for the model.
        unsafe { self.data.as_ref() }
    }

    fn d_mut(&mut self) -> &mut sys::mjData {
        // SAFETY: &mut self gives exclusive access to the data.
        unsafe { self.data.as_mut() }
    }

    /// Resolves a name to its index (once, at load time).
    pub fn id(&self, kind: ObjKind, name: &str) -> Result<usize, MjError> {
        let c = CString::new(name).map_err(|_| MjError::Nul)?;
        // SAFETY: valid model, NUL-terminated name.
        let id = unsafe { sys::mj_name2id(self.model.as_ptr(), kind.code(), c.as_ptr()) };
        usize::try_from(id).map_err(|_| MjError::UnknownName {
            kind,
            name: name.into(),
        })
    }

    /// The qpos index of joint `joint` (from [`Sim::id`]).
    pub fn joint_qpos(&self, joint: usize) -> usize {
        assert!(joint < self.m().njnt as usize, "joint id out of range");
        // SAFETY: jnt_qposadr holds njnt values; index checked above.
        unsafe { *self.m().jnt_qposadr.add(joint) as usize }
    }

    /// The qvel index of joint `joint`.
    pub fn joint_dof(&self, joint: usize) -> usize {
        assert!(joint < self.m().njnt as usize, "joint id out of range");
        // SAFETY: jnt_dofadr holds njnt values; index checked above.
        unsafe { *self.m().jnt_dofadr.add(joint) as usize }
    }

    /// Where joint `name`'s coordinates live: (its first qpos index, its
    /// first qvel index), resolved once at load like every name.
    pub fn joint_address(&self, name: &str) -> Result<(usize, usize), MjError> {
        let j = self.id(ObjKind::Joint, name)?;
        Ok((self.joint_qpos(j), self.joint_dof(j)))
    }

    /// Number of generalised coordinates.
    pub fn nq(&self) -> usize {
        self.m().nq as usize
    }

    /// Number of degrees of freedom.
    pub fn nv(&self) -> usize {
        self.m().nv as usize
    }

    /// Number of actuators.
    pub fn nu(&self) -> usize {
        self.m().nu as usize
    }

    /// The integration timestep (seconds).
    pub fn timestep(&self) -> f64 {
        self.m().opt.timestep
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.d().time
    }

    /// Steps taken since the last reset.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Positions (nq).
    pub fn qpos(&self) -> &[f64] {
        // SAFETY: qpos holds nq values for the data's lifetime.
        unsafe { std::slice::from_raw_parts(self.d().qpos, self.nq()) }
    }

    /// Positions, writable (call [`Sim::forward`] after editing).
    pub fn qpos_mut(&mut self) -> &mut [f64] {
        let n = self.nq();
        // SAFETY: exclusive access through &mut self; nq values.
        unsafe { std::slice::from_raw_parts_mut(self.d_mut().qpos, n) }
    }

    /// Velocities (nv).
    pub fn qvel(&self) -> &[f64] {
        // SAFETY: qvel holds nv values.
        unsafe { std::slice::from_raw_parts(self.d().qvel, self.nv()) }
    }

    /// Velocities, writable.
    pub fn qvel_mut(&mut self) -> &mut [f64] {
        let n = self.nv();
        // SAFETY: exclusive access; nv values.
        unsafe { std::slice::from_raw_parts_mut(self.d_mut().qvel, n) }
    }

    /// World position of body `id` (after a step or [`Sim::forward`]).
    pub fn body_pos(&self, id: usize) -> [f64; 3] {
        assert!(id < self.m().nbody as usize, "body id out of range");
        // SAFETY: xpos holds 3·nbody values; id checked above.
        let p = unsafe { std::slice::from_raw_parts(self.d().xpos.add(3 * id), 3) };
        [p[0], p[1], p[2]]
    }

    /// World position of site `id` (after a step or [`Sim::forward`]).
    pub fn site_pos(&self, id: usize) -> [f64; 3] {
        assert!(id < self.m().nsite as usize, "site id out of range");
        // SAFETY: site_xpos holds 3·nsite values; id checked above.
        let p = unsafe { std::slice::from_raw_parts(self.d().site_xpos.add(3 * id), 3) };
        [p[0], p[1], p[2]]
    }

    /// The geom pairs in contact now (after a step or [`Sim::forward`]).
    pub fn contacts(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let n = self.d().ncon.max(0) as usize;
        // SAFETY: contact holds ncon active entries after a step/forward.
        let c = unsafe { std::slice::from_raw_parts(self.d().contact, n) };
        c.iter().map(|c| (c.geom1 as usize, c.geom2 as usize))
    }

    /// Moves mocap body `body` (a body id from [`Sim::id`]) to `pos`; the
    /// mocap has no dynamics, constraints welded to it follow.
    pub fn set_mocap_pos(&mut self, body: usize, pos: [f64; 3]) -> Result<(), MjError> {
        assert!(body < self.m().nbody as usize, "body id out of range");
        // SAFETY: body_mocapid holds nbody values; id checked above.
        let mocap = unsafe { *self.m().body_mocapid.add(body) };
        let Ok(mocap) = usize::try_from(mocap) else {
            return Err(MjError::Control(format!("body {body} is not a mocap body")));
        };
        if !pos.iter().all(|x| x.is_finite()) {
            return Err(MjError::Control("mocap position is not finite".into()));
        }
        // SAFETY: mocap_pos holds 3·nmocap values; mocap < nmocap by construction.
        unsafe { std::slice::from_raw_parts_mut(self.d_mut().mocap_pos.add(3 * mocap), 3) }
            .copy_from_slice(&pos);
        Ok(())
    }

    /// Sets the controls (nu values, finite).
    pub fn set_ctrl(&mut self, ctrl: &[f64]) -> Result<(), MjError> {
        if ctrl.len() != self.nu() {
            return Err(MjError::Control(format!(
                "{} values for {} actuators",
                ctrl.len(),
                self.nu()
            )));
        }
        if let Some(i) = ctrl.iter().position(|c| !c.is_finite()) {
            return Err(MjError::Control(format!("value {i} is not finite")));
        }
        let n = self.nu();
        // SAFETY: ctrl holds nu values; exclusive access.
        unsafe { std::slice::from_raw_parts_mut(self.d_mut().ctrl, n) }.copy_from_slice(ctrl);
        Ok(())
    }

    /// The raw model and data (for benchmarks against bare `mj_step` and for
    /// calls this wrapper does not cover). The pointers stay valid while
    /// `self` lives; MuJoCo's warnings are not checked on raw calls.
    pub fn as_raw(&mut self) -> (*const sys::mjModel, *mut sys::mjData) {
        (self.model.as_ptr(), self.data.as_ptr())
    }

    /// The model and data, read-only, for the renderer's copies.
    pub(crate) fn raw_parts(&self) -> (*const sys::mjModel, *const sys::mjData) {
        (self.model.as_ptr(), self.data.as_ptr())
    }

    /// Where the renderer lives.
    pub(crate) fn render_slot(&self) -> &super::render::RenderSlot {
        &self.renderer
    }

    /// The model's named cameras.
    pub(crate) fn camera_names(&self) -> Vec<String> {
        let m = self.m();
        (0..m.ncam.max(0) as usize)
            .filter_map(|k| {
                // SAFETY: name_camadr holds ncam offsets into the names
                // buffer of NUL-terminated strings.
                let name = unsafe { CStr::from_ptr(m.names.add(*m.name_camadr.add(k) as usize)) };
                let name = name.to_string_lossy();
                (!name.is_empty()).then(|| name.into_owned())
            })
            .collect()
    }

    /// Resets to the model's initial state.
    pub fn reset(&mut self) {
        // SAFETY: valid model and data, exclusive access.
        unsafe { sys::mj_resetData(self.model.as_ptr(), self.data.as_ptr()) };
        self.steps = 0;
    }

    /// Recomputes derived quantities (positions of bodies, …) without
    /// advancing time.
    pub fn forward(&mut self) -> Result<(), MjError> {
        // SAFETY: valid model and data, exclusive access.
        unsafe { sys::mj_forward(self.model.as_ptr(), self.data.as_ptr()) };
        self.check()
    }

    /// One integration step; warnings and divergence are errors.
    pub fn step(&mut self) -> Result<(), MjError> {
        // SAFETY: valid model and data, exclusive access.
        unsafe { sys::mj_step(self.model.as_ptr(), self.data.as_ptr()) };
        self.check()?;
        self.steps += 1;
        Ok(())
    }

    /// Any warning counted since the last reset is an error: a successful
    /// call never leaves one behind, so no counts need saving beforehand.
    fn check(&self) -> Result<(), MjError> {
        for (k, w) in self.d().warning.iter().take(8).enumerate() {
            if w.number > 0 {
                return Err(MjError::Warning {
                    warning: WARNINGS[k],
                    step: self.steps,
                    info: w.lastinfo,
                });
            }
        }
        // SAFETY: qacc holds nv values.
        let qacc = unsafe { std::slice::from_raw_parts(self.d().qacc, self.nv()) };
        if qacc.iter().any(|a| !a.is_finite()) {
            return Err(MjError::Diverged { step: self.steps });
        }
        Ok(())
    }
}

impl Drop for Sim {
    fn drop(&mut self) {
        // The renderer's copies are its own; drop it first all the same.
        drop(std::mem::take(&mut self.renderer));
        // SAFETY: we own both; the data is freed before its model.
        unsafe {
            sys::mj_deleteData(self.data.as_ptr());
            sys::mj_deleteModel(self.model.as_ptr());
        }
    }
}

/// mj_loadXML with its error buffer turned into a typed error.
///
/// # Safety
/// `vfs` is NULL or a valid VFS holding `file`.
unsafe fn load(
    file: &CString,
    vfs: *const sys::mjVFS,
    origin: &str,
) -> Result<NonNull<sys::mjModel>, MjError> {
    let mut error = [0 as std::ffi::c_char; 1000];
    // SAFETY: per the caller; the error buffer's size is passed.
    let m = unsafe { sys::mj_loadXML(file.as_ptr(), vfs, error.as_mut_ptr(), error.len() as i32) };
    NonNull::new(m).ok_or_else(|| {
        // SAFETY: MuJoCo writes a NUL-terminated message into the buffer.
        let message = unsafe { CStr::from_ptr(error.as_ptr()) }
            .to_string_lossy()
            .trim()
            .to_string();
        MjError::Load {
            origin: origin.into(),
            message: if message.is_empty() {
                "unknown error".into()
            } else {
                message
            },
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const POINT: &str = r#"<mujoco model="point">
  <option timestep="0.01" integrator="RK4"/>
  <worldbody>
    <body name="agent" pos="0 0 0.02">
      <joint name="x" type="slide" axis="1 0 0" damping="0.1"/>
      <joint name="y" type="slide" axis="0 1 0" damping="0.1"/>
      <geom type="sphere" size="0.02" mass="1"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="x" gear="10" ctrlrange="-1 1" ctrllimited="true"/>
    <motor joint="y" gear="10" ctrlrange="-1 1" ctrllimited="true"/>
  </actuator>
</mujoco>"#;

    #[test]
    fn the_library_matches_the_headers() {
        check_version().expect("version");
        assert!(version().starts_with("2."), "{}", version());
    }

    #[test]
    fn a_model_from_a_string_steps_and_resets() {
        let mut sim = Sim::from_xml_str(POINT, "point").expect("load");
        assert_eq!((sim.nq(), sim.nv(), sim.nu()), (2, 2, 2));
        assert_eq!(sim.timestep(), 0.01);
        let agent = sim.id(ObjKind::Body, "agent").expect("body");
        // 1 s of quasi-random control: no warning, and it moves.
        for k in 0..100 {
            let t = k as f64 * 0.37;
            sim.set_ctrl(&[t.sin(), (1.7 * t).cos()]).expect("ctrl");
            sim.step().expect("step");
        }
        assert_eq!(sim.steps(), 100);
        assert!((sim.time() - 1.0).abs() < 1e-9);
        assert!(sim.qpos().iter().any(|q| q.abs() > 1e-3));
        // Body positions are those of the last forward pass: refresh them.
        sim.forward().expect("forward");
        assert!((sim.body_pos(agent)[0] - sim.qpos()[0]).abs() < 1e-12);
        sim.reset();
        assert_eq!(sim.qpos(), &[0.0, 0.0]);
        assert_eq!(sim.steps(), 0);
    }

    /// Regression (fuzz/regressions/mjcf/empty): the empty text made
    /// MuJoCo exit the process from mj_makeEmptyFileVFS.
    #[test]
    fn empty_text_is_a_typed_error_not_an_exit() {
        let e = Sim::from_xml_str("", "empty").err().expect("empty text");
        assert!(
            matches!(&e, MjError::Load { origin, .. } if origin == "empty"),
            "{e}"
        );
        assert!(Sim::from_xml_str(" \n", "blank").is_err());
    }

    #[test]
    fn errors_are_typed_and_carry_mujocos_message() {
        let e = Sim::from_xml_str(
            "<mujoco><worldbody><body><geom type=\"sphere\"/></body>",
            "bad",
        )
        .err()
        .expect("malformed XML");
        assert!(
            matches!(&e, MjError::Load { origin, message } if origin == "bad" && !message.is_empty()),
            "{e}"
        );
        let e = Sim::from_xml_str(
            "<mujoco><worldbody><geom type=\"cylinderz\"/></worldbody></mujoco>",
            "t",
        )
        .err()
        .expect("bad attribute");
        assert!(
            e.to_string().contains("cylinderz") || e.to_string().contains("type"),
            "{e}"
        );
        let sim = Sim::from_xml_str(POINT, "point").expect("load");
        assert!(matches!(
            sim.id(ObjKind::Joint, "z"),
            Err(MjError::UnknownName {
                kind: ObjKind::Joint,
                ..
            })
        ));
        let e = Sim::from_file(Path::new("/nonexistent/model.xml"))
            .err()
            .expect("no file");
        assert!(matches!(e, MjError::Load { .. }));
    }

    #[test]
    fn bad_controls_and_instability_are_reported_with_the_step() {
        let mut sim = Sim::from_xml_str(POINT, "point").expect("load");
        assert!(matches!(sim.set_ctrl(&[0.0]), Err(MjError::Control(_))));
        assert!(matches!(
            sim.set_ctrl(&[f64::NAN, 0.0]),
            Err(MjError::Control(_))
        ));
        // A NaN velocity written directly makes MuJoCo raise BADQVEL.
        sim.step().expect("step");
        sim.qvel_mut()[0] = f64::NAN;
        let e = sim.step().expect_err("NaN state");
        assert!(
            matches!(
                e,
                MjError::Warning { step: 1, .. } | MjError::Diverged { step: 1 }
            ),
            "{e}"
        );
    }
}

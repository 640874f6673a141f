//! A safe face over the system Open Dynamics Engine (via `ode-sys`).
//!
//! # Ownership model
//! One [`Sim`] owns everything ODE creates for it: the world and its bodies
//! and hinge joints, the collision space and its geoms, and the contact joint
//! group. Callers hold plain [`Body`], [`Geom`] and [`Joint`] handles, which
//! are indices into the `Sim` that made them, so a handle can never outlive
//! the object it names: every ODE object dies with its `Sim`, in one stated
//! order (see [`Sim`]'s fields). Using a handle on a `Sim` that did not make
//! it is a logic error that panics on an out-of-range index or names another
//! object; it is never undefined behaviour.
//!
//! # Threads
//! ODE needs process-wide init (done once, in a `Once`, never shut down) and
//! per-thread data. A `Sim` holds a reference-counted per-thread guard and is
//! `!Send`, so it is created, stepped and dropped on one thread. Independent
//! runs on other threads each build their own `Sim`.
//!
//! # Determinism
//! `dWorldQuickStep` reorders constraints with ODE's random generator, whose
//! seed is a single process-wide static. Each `Sim` keeps a seed of its own
//! and quick-steps under a process-wide lock that installs it, steps, and
//! saves it back; so a `Sim` gives the same result bit for bit whatever other
//! `Sim`s exist or run on other threads. `dWorldStep` draws no random numbers
//! (ODE 0.16's `lcp.cpp` calls `dRand` only in its own test solver and in a
//! commented-out swap), so exact steps take no lock and the steps of
//! `Sim`s on different threads overlap; quick steps of different `Sim`s do
//! not.
//!
//! # Units
//! SI throughout: metres, kilograms, seconds, radians, newtons, N·m.
//!
//! # Panics in callbacks
//! [`Sim::collide`] runs the caller's surface closure inside ODE's
//! `dSpaceCollide`. A panic there is caught before it can unwind into C,
//! collision stops, and the panic resumes once control is back in Rust.

#![deny(clippy::undocumented_unsafe_blocks)]

use std::any::Any;
use std::cell::Cell;
use std::ffi::CStr;
use std::fmt;
use std::marker::PhantomData;
use std::os::raw::c_void;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicIsize, Ordering};
use std::sync::OnceLock;

use ode_sys as sys;

/// What can go wrong talking to libode.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OdeError {
    /// libode was built with single precision; our structs assume `dReal = f64`.
    NotDoublePrecision { configuration: String },
    /// `dAllocateODEDataForThread` failed.
    ThreadData,
    /// `dWorldStep`/`dWorldQuickStep` reported failure (out of memory).
    StepFailed,
    /// An argument ODE cannot take (named).
    Invalid(&'static str),
}

impl fmt::Display for OdeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OdeError::NotDoublePrecision { configuration } => write!(
                f,
                "the system libode is not built in double precision (its configuration: \
                 `{configuration}`); install Debian's libode-dev, which is"
            ),
            OdeError::ThreadData => write!(f, "ODE could not allocate its per-thread data"),
            OdeError::StepFailed => write!(f, "ODE failed to step the world (out of memory)"),
            OdeError::Invalid(what) => write!(f, "ODE cannot take these {what}"),
        }
    }
}

impl std::error::Error for OdeError {}

static INIT: OnceLock<Result<(), OdeError>> = OnceLock::new();

/// Initialises libode once per process and checks that it is double precision.
/// Calling it again returns the first result and does nothing else.
pub fn init() -> Result<(), OdeError> {
    INIT.get_or_init(|| {
        // SAFETY: dInitODE2 may be called before any other ODE function; the
        // OnceLock guarantees it runs once per process, and we never call
        // dCloseODE, so the library stays initialised for every later call.
        unsafe { sys::dInitODE2(0) };
        let token = c"ODE_double_precision";
        // SAFETY: `token` is a NUL-terminated static string; ODE only reads it.
        let double = unsafe { sys::dCheckConfiguration(token.as_ptr()) } == 1;
        if double {
            Ok(())
        } else {
            Err(OdeError::NotDoublePrecision {
                configuration: configuration(),
            })
        }
    })
    .clone()
}

/// libode's configuration string, e.g. `"ODE ... ODE_double_precision"`.
pub fn configuration() -> String {
    // SAFETY: dGetConfiguration returns a pointer to a static NUL-terminated
    // string owned by libode (valid for the life of the process).
    unsafe { CStr::from_ptr(sys::dGetConfiguration()) }
        .to_string_lossy()
        .into_owned()
}

static LIVE: AtomicIsize = AtomicIsize::new(0);

/// Held while a world quick-steps: the random seed is global state (see
/// the crate docs on determinism).
static STEP_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Number of ODE objects (worlds, spaces, joint groups, bodies, joints, geoms)
/// that some [`Sim`] in this process has created and not yet destroyed.
/// Contact joints are not counted: they live and die with their group.
pub fn live_objects() -> isize {
    LIVE.load(Ordering::SeqCst)
}

fn created() {
    LIVE.fetch_add(1, Ordering::SeqCst);
}

fn destroyed() {
    LIVE.fetch_sub(1, Ordering::SeqCst);
}

thread_local! {
    static THREAD_USERS: Cell<usize> = const { Cell::new(0) };
}

/// Holds ODE's per-thread data for as long as any `Sim` on this thread lives.
/// `!Send` (raw-pointer marker): the data belongs to the thread that made it.
struct ThreadGuard {
    _not_send: PhantomData<*const ()>,
}

impl ThreadGuard {
    fn acquire() -> Result<ThreadGuard, OdeError> {
        init()?;
        THREAD_USERS.with(|users| {
            if users.get() == 0 {
                // SAFETY: ODE is initialised (init above); allocating the
                // calling thread's data has no other precondition.
                let ok = unsafe { sys::dAllocateODEDataForThread(sys::dAllocateMaskAll) };
                if ok == 0 {
                    return Err(OdeError::ThreadData);
                }
            }
            users.set(users.get() + 1);
            Ok(ThreadGuard {
                _not_send: PhantomData,
            })
        })
    }
}

impl Drop for ThreadGuard {
    fn drop(&mut self) {
        THREAD_USERS.with(|users| {
            users.set(users.get() - 1);
            if users.get() == 0 {
                // SAFETY: this was the last Sim on this thread, and the guard is
                // dropped after that Sim's world, space and group (field order),
                // so no ODE object of this thread is still in use.
                unsafe { sys::dCleanupODEAllDataForThread() };
            }
        });
    }
}

/// A rigid body of a [`Sim`]. Its position is its centre of mass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Body(u32);

/// A collision geometry of a [`Sim`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Geom(u32);

/// A hinge joint of a [`Sim`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Joint(u32);

impl Body {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}
impl Geom {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}
impl Joint {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Mass and inertia about the centre of mass, in the body's own frame.
#[derive(Debug, Clone, Copy)]
pub struct Mass(sys::dMass);

impl Mass {
    /// A solid box of total mass `kg` with side lengths along the body's x, y, z.
    pub fn solid_box(kg: f64, lx: f64, ly: f64, lz: f64) -> Mass {
        let mut m = sys::dMass::default();
        // SAFETY: `m` is a valid, exclusively borrowed dMass.
        unsafe { sys::dMassSetBoxTotal(&mut m, kg, lx, ly, lz) };
        Mass(m)
    }

    /// A solid sphere of total mass `kg`.
    pub fn sphere(kg: f64, radius: f64) -> Mass {
        let mut m = sys::dMass::default();
        // SAFETY: `m` is a valid, exclusively borrowed dMass.
        unsafe { sys::dMassSetSphereTotal(&mut m, kg, radius) };
        Mass(m)
    }

    pub fn kg(&self) -> f64 {
        self.0.mass
    }

    /// This mass with `inertia` kg·m² more about `axis` (unit, in the
    /// body's frame) through the centre of mass: a geared rotor's inertia
    /// seen at the joint (its armature), carried by the body it turns.
    pub fn with_axis_inertia(mut self, axis: [f64; 3], inertia: f64) -> Mass {
        let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        let a = axis.map(|x| x / n);
        // dMatrix3 is 3 rows of 4; the inertia tensor is its 3×3 part.
        for r in 0..3 {
            for c in 0..3 {
                self.0.I[4 * r + c] += inertia * a[r] * a[c];
            }
        }
        self
    }

    /// True if the mass is positive and the inertia positive definite.
    pub fn is_valid(&self) -> bool {
        // SAFETY: reads a valid dMass.
        unsafe { sys::dMassCheck(&self.0) == 1 }
    }
}

/// World-wide constants of a [`Sim`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldConfig {
    /// m/s², world frame.
    pub gravity: [f64; 3],
    /// Global error reduction parameter, 0..1.
    pub erp: f64,
    /// Global constraint force mixing (softness), ≥ 0.
    pub cfm: f64,
    /// Iterations of the QuickStep (projected Gauss–Seidel) solver.
    pub quickstep_iterations: u32,
    /// Penetration allowed before contacts push back, m.
    pub contact_surface_layer: f64,
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            gravity: [0.0, 0.0, -9.81],
            erp: 0.2,
            cfm: 1e-5,
            quickstep_iterations: 20,
            contact_surface_layer: 0.001,
        }
    }
}

/// Which ODE stepper advances the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// `dWorldQuickStep`: iterative, O(n), the default.
    #[default]
    Quick,
    /// `dWorldStep`: the exact (big-matrix) solver, slower and stiffer.
    Exact,
}

/// Hinge joint parameters (ODE's `dParam*`, first axis).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// Low stop angle, rad (≥ −π).
    LoStop,
    /// High stop angle, rad (≤ π).
    HiStop,
    /// Motor target velocity, rad/s.
    Vel,
    /// Maximum motor torque, N·m; 0 disables the motor.
    FMax,
    /// Constraint softness of the joint.
    Cfm,
    /// Error reduction at the stops.
    StopErp,
    /// Softness at the stops.
    StopCfm,
}

impl Param {
    fn raw(self) -> i32 {
        match self {
            Param::LoStop => sys::dParamLoStop,
            Param::HiStop => sys::dParamHiStop,
            Param::Vel => sys::dParamVel,
            Param::FMax => sys::dParamFMax,
            Param::Cfm => sys::dParamCFM,
            Param::StopErp => sys::dParamStopERP,
            Param::StopCfm => sys::dParamStopCFM,
        }
    }
}

/// Contact surface for one colliding pair (approximate friction pyramid).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Coulomb friction coefficient.
    pub mu: f64,
    /// Contact error reduction, 0..1.
    pub soft_erp: f64,
    /// Contact softness, ≥ 0.
    pub soft_cfm: f64,
}

/// One contact point found by [`Sim::collide`], copied out of ODE so it can be
/// read after the contact joints are gone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub geom1: Geom,
    pub geom2: Geom,
    /// World position, m.
    pub pos: [f64; 3],
    /// Unit normal, pointing into geom1.
    pub normal: [f64; 3],
    /// Penetration depth, m.
    pub depth: f64,
}

/// Force and torque a hinge applies, in world coordinates (N, N·m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Feedback {
    pub force1: [f64; 3],
    pub torque1: [f64; 3],
    pub force2: [f64; 3],
    pub torque2: [f64; 3],
}

/// Most contact points kept for one geom pair (a sphere on a plane needs 1,
/// a box on a plane up to 4).
pub const MAX_CONTACTS_PER_PAIR: usize = 4;

struct ContactGroup {
    id: sys::dJointGroupID,
}

impl Drop for ContactGroup {
    fn drop(&mut self) {
        // SAFETY: `id` came from dJointGroupCreate and is destroyed once, here;
        // its contact joints reference bodies of the world, which is dropped
        // after this group (Sim field order).
        unsafe { sys::dJointGroupDestroy(self.id) };
        destroyed();
    }
}

struct Space {
    id: sys::dSpaceID,
    geoms: Vec<sys::dGeomID>,
    /// The body each geom is attached to, if any.
    geom_bodies: Vec<Option<Body>>,
}

impl Drop for Space {
    fn drop(&mut self) {
        for &g in &self.geoms {
            // SAFETY: each geom was created in this space and is destroyed
            // once, here. Bodies it is attached to still exist (the world is
            // dropped after the space), so ODE can detach it from them.
            unsafe { sys::dGeomDestroy(g) };
            destroyed();
        }
        // SAFETY: the space is empty now (cleanup mode 0 was set, and every
        // geom was destroyed above); destroyed once.
        unsafe { sys::dSpaceDestroy(self.id) };
        destroyed();
    }
}

/// Height samples ODE copied for a heightfield geom.
struct HeightfieldData {
    id: sys::dHeightfieldDataID,
}

impl Drop for HeightfieldData {
    fn drop(&mut self) {
        // SAFETY: `id` came from dGeomHeightfieldDataCreate and is destroyed
        // once, here, after the space has destroyed the geom that used it
        // (Sim field order).
        unsafe { sys::dGeomHeightfieldDataDestroy(self.id) };
        destroyed();
    }
}

struct World {
    id: sys::dWorldID,
    /// A self-threaded stepping implementation of this world's own: ODE's
    /// shared default one breaks when worlds on two threads step at once.
    threading: sys::dThreadingImplementationID,
    bodies: Vec<sys::dBodyID>,
    joints: Vec<sys::dJointID>,
    /// Boxed so the address ODE writes to stays put; one per joint, used
    /// only where feedback was enabled.
    #[allow(clippy::vec_box)]
    // the Box is the point: ODE keeps its address while the Vec grows
    feedback: Vec<Box<sys::dJointFeedback>>,
}

impl Drop for World {
    fn drop(&mut self) {
        for &j in &self.joints {
            // SAFETY: each hinge was created in this world, outside any group,
            // and is destroyed once, here, before the bodies it joins.
            unsafe { sys::dJointDestroy(j) };
            destroyed();
        }
        for &b in &self.bodies {
            // SAFETY: each body belongs to this world and is destroyed once;
            // its geoms were destroyed with the space, which drops first.
            unsafe { sys::dBodyDestroy(b) };
            destroyed();
        }
        // SAFETY: the threading implementation is detached from the world
        // before it is shut down and freed (ODE's demos do the same); the world
        // is empty then and destroyed once. Feedback boxes are freed after
        // this (field drop), when no joint can write to them any more.
        unsafe {
            sys::dWorldSetStepThreadingImplementation(
                self.id,
                std::ptr::null(),
                std::ptr::null_mut(),
            );
            sys::dThreadingImplementationShutdownProcessing(self.threading);
            sys::dThreadingFreeImplementation(self.threading);
            sys::dWorldDestroy(self.id);
        }
        destroyed();
    }
}

/// A simulation: one ODE world, its collision space and its contact group.
///
/// Teardown order is the field order, and it matters: the contact group goes
/// first (its joints point at bodies), then the space (its geoms are attached
/// to bodies), then the world (hinges, then bodies), and last the per-thread
/// data. `tests/lifecycle.rs` checks that no ODE object is left behind.
pub struct Sim {
    contacts: ContactGroup,
    space: Space,
    /// Dropped after the space, whose heightfield geoms use them.
    heightfields: Vec<HeightfieldData>,
    world: World,
    _thread: ThreadGuard,
    solver: Solver,
    /// This simulation's state of ODE's random generator.
    seed: std::os::raw::c_ulong,
    found: Vec<Contact>,
    scratch: [sys::dContactGeom; MAX_CONTACTS_PER_PAIR],
}

/// Puts a static placeable geom at `pos`, turned by `rot` (row-major).
fn place(g: sys::dGeomID, pos: [f64; 3], rot: [[f64; 3]; 3]) {
    let mut m: sys::dMatrix3 = [0.0; 12];
    for r in 0..3 {
        m[4 * r..4 * r + 3].copy_from_slice(&rot[r]);
    }
    // SAFETY: `g` is a live placeable geom without a body; `m` is a dMatrix3
    // (12 doubles), read during the call.
    unsafe {
        sys::dGeomSetPosition(g, pos[0], pos[1], pos[2]);
        sys::dGeomSetRotation(g, m.as_ptr());
    }
}

/// Copies three doubles out of an ODE vector.
///
/// # Safety
/// `p` must point at three readable, initialised doubles (an ODE dVector3 or
/// a row of a dMatrix3), valid for the duration of the call.
unsafe fn v3(p: *const f64) -> [f64; 3] {
    // SAFETY: the caller guarantees three readable doubles at `p`.
    unsafe { [*p, *p.add(1), *p.add(2)] }
}

impl Sim {
    /// Makes an empty world and space; the ground and robot are added after.
    pub fn new(cfg: &WorldConfig, solver: Solver) -> Result<Sim, OdeError> {
        let thread = ThreadGuard::acquire()?;
        // SAFETY: ODE is initialised and this thread has its data (guard).
        let world = unsafe { sys::dWorldCreate() };
        created();
        // SAFETY: `world` is a live world of ours; plain setters.
        unsafe {
            sys::dWorldSetGravity(world, cfg.gravity[0], cfg.gravity[1], cfg.gravity[2]);
            sys::dWorldSetERP(world, cfg.erp);
            sys::dWorldSetCFM(world, cfg.cfm);
            sys::dWorldSetQuickStepNumIterations(world, cfg.quickstep_iterations as i32);
            sys::dWorldSetContactSurfaceLayer(world, cfg.contact_surface_layer);
            sys::dWorldSetAutoDisableFlag(world, 0);
        }
        // SAFETY: allocation has no precondition; the functions table belongs
        // to the implementation, which outlives its use by the world (freed
        // in World::drop after being detached).
        let threading = unsafe {
            let t = sys::dThreadingAllocateSelfThreadedImplementation();
            let f = sys::dThreadingImplementationGetFunctions(t);
            sys::dWorldSetStepThreadingImplementation(world, f, t);
            t
        };
        let world = World {
            id: world,
            threading,
            bodies: Vec::new(),
            joints: Vec::new(),
            feedback: Vec::new(),
        };
        // SAFETY: a null parent makes a top-level space.
        let space = unsafe { sys::dSimpleSpaceCreate(std::ptr::null_mut()) };
        created();
        // SAFETY: live space; cleanup 0 = we destroy the geoms ourselves.
        unsafe { sys::dSpaceSetCleanup(space, 0) };
        let space = Space {
            id: space,
            geoms: Vec::new(),
            geom_bodies: Vec::new(),
        };
        // SAFETY: 0 = default size; no other precondition.
        let group = unsafe { sys::dJointGroupCreate(0) };
        created();
        Ok(Sim {
            contacts: ContactGroup { id: group },
            space,
            heightfields: Vec::new(),
            world,
            _thread: thread,
            solver,
            seed: 0,
            found: Vec::with_capacity(64),
            scratch: [sys::dContactGeom::default(); MAX_CONTACTS_PER_PAIR],
        })
    }

    /// The world's gravity, m/s², world frame.
    pub fn set_gravity(&mut self, g: [f64; 3]) {
        // SAFETY: live world; a plain setter.
        unsafe { sys::dWorldSetGravity(self.world.id, g[0], g[1], g[2]) };
    }

    // ---- bodies -----------------------------------------------------------

    /// Adds a body whose centre of mass is at `pos`, with orientation `rot`
    /// (row-major 3×3, body axes to world) and mass `mass` in body axes.
    pub fn add_body(&mut self, pos: [f64; 3], rot: [[f64; 3]; 3], mass: &Mass) -> Body {
        let r = [
            rot[0][0], rot[0][1], rot[0][2], 0.0, rot[1][0], rot[1][1], rot[1][2], 0.0, rot[2][0],
            rot[2][1], rot[2][2], 0.0,
        ];
        // SAFETY: the world is live; `r` is a full dMatrix3 (12 doubles) and
        // `mass.0` a valid dMass, both only read during the calls.
        let b = unsafe {
            let b = sys::dBodyCreate(self.world.id);
            sys::dBodySetPosition(b, pos[0], pos[1], pos[2]);
            sys::dBodySetRotation(b, r.as_ptr());
            sys::dBodySetMass(b, &mass.0);
            b
        };
        created();
        self.world.bodies.push(b);
        Body(self.world.bodies.len() as u32 - 1)
    }

    pub fn body_count(&self) -> usize {
        self.world.bodies.len()
    }

    fn body_id(&self, b: Body) -> sys::dBodyID {
        self.world.bodies[b.index()]
    }

    /// Centre of mass, world frame, m.
    #[inline]
    pub fn body_position(&self, b: Body) -> [f64; 3] {
        // SAFETY: live body; the returned pointer is read at once.
        unsafe { v3(sys::dBodyGetPosition(self.body_id(b))) }
    }

    /// Orientation as a row-major 3×3 matrix (body axes to world).
    #[inline]
    pub fn body_rotation(&self, b: Body) -> [[f64; 3]; 3] {
        // SAFETY: live body; ODE returns a dMatrix3 (3 rows of 4 doubles).
        let p = unsafe { sys::dBodyGetRotation(self.body_id(b)) };
        // SAFETY: offsets 0, 4 and 8 start the three rows inside the dMatrix3,
        // each with three readable doubles.
        unsafe { [v3(p), v3(p.add(4)), v3(p.add(8))] }
    }

    /// Linear velocity of the centre of mass, m/s.
    #[inline]
    pub fn body_linear_velocity(&self, b: Body) -> [f64; 3] {
        // SAFETY: live body; read at once.
        unsafe { v3(sys::dBodyGetLinearVel(self.body_id(b))) }
    }

    /// Angular velocity, world frame, rad/s.
    #[inline]
    pub fn body_angular_velocity(&self, b: Body) -> [f64; 3] {
        // SAFETY: live body; read at once.
        unsafe { v3(sys::dBodyGetAngularVel(self.body_id(b))) }
    }

    /// World position of a point given in the body's frame (relative to its COM).
    #[inline]
    pub fn body_point(&self, b: Body, local: [f64; 3]) -> [f64; 3] {
        let mut out = [0.0; 4];
        // SAFETY: live body; `out` has room for the dVector3 ODE writes.
        unsafe {
            sys::dBodyGetRelPointPos(
                self.body_id(b),
                local[0],
                local[1],
                local[2],
                out.as_mut_ptr(),
            )
        };
        [out[0], out[1], out[2]]
    }

    pub fn body_mass(&self, b: Body) -> f64 {
        let mut m = sys::dMass::default();
        // SAFETY: live body; `m` is a valid out-parameter.
        unsafe { sys::dBodyGetMass(self.body_id(b), &mut m) };
        m.mass
    }

    /// Adds a force (N, world frame) at the centre of mass for the next step.
    pub fn add_force(&mut self, b: Body, f: [f64; 3]) {
        // SAFETY: live body.
        unsafe { sys::dBodyAddForce(self.body_id(b), f[0], f[1], f[2]) };
    }

    /// Moves a body (teleport): used to pose a model, not during a run.
    pub fn set_body_pose(&mut self, b: Body, pos: [f64; 3], rot: [[f64; 3]; 3]) {
        let r = [
            rot[0][0], rot[0][1], rot[0][2], 0.0, rot[1][0], rot[1][1], rot[1][2], 0.0, rot[2][0],
            rot[2][1], rot[2][2], 0.0,
        ];
        // SAFETY: live body; `r` is a full dMatrix3.
        unsafe {
            sys::dBodySetPosition(self.body_id(b), pos[0], pos[1], pos[2]);
            sys::dBodySetRotation(self.body_id(b), r.as_ptr());
            sys::dBodySetLinearVel(self.body_id(b), 0.0, 0.0, 0.0);
            sys::dBodySetAngularVel(self.body_id(b), 0.0, 0.0, 0.0);
        }
    }

    /// Sets a body's linear (m/s) and angular (rad/s, world frame) velocity.
    pub fn set_body_velocity(&mut self, b: Body, linear: [f64; 3], angular: [f64; 3]) {
        // SAFETY: live body; ODE copies the values.
        unsafe {
            sys::dBodySetLinearVel(self.body_id(b), linear[0], linear[1], linear[2]);
            sys::dBodySetAngularVel(self.body_id(b), angular[0], angular[1], angular[2]);
        }
    }

    // ---- joints -----------------------------------------------------------

    /// A hinge between `b1` and `b2` (`None` = the static world) at `anchor`
    /// about `axis` (world frame). Its angle is that of `b1` relative to `b2`
    /// about `axis`, zero in the pose the bodies have now.
    pub fn add_hinge(
        &mut self,
        b1: Body,
        b2: Option<Body>,
        anchor: [f64; 3],
        axis: [f64; 3],
    ) -> Joint {
        let id1 = self.body_id(b1);
        let id2 = b2.map_or(std::ptr::null_mut(), |b| self.body_id(b));
        // SAFETY: live world and bodies; a null group makes a standalone
        // joint, destroyed by World::drop.
        let j = unsafe {
            let j = sys::dJointCreateHinge(self.world.id, std::ptr::null_mut());
            sys::dJointAttach(j, id1, id2);
            sys::dJointSetHingeAnchor(j, anchor[0], anchor[1], anchor[2]);
            sys::dJointSetHingeAxis(j, axis[0], axis[1], axis[2]);
            j
        };
        created();
        self.world.joints.push(j);
        self.world
            .feedback
            .push(Box::new(sys::dJointFeedback::default()));
        Joint(self.world.joints.len() as u32 - 1)
    }

    /// Welds `b2` to `b1` where they are now (a fixed joint: a payload on
    /// the trunk). It has no handle: none of the hinge calls apply to it.
    pub fn fix(&mut self, b1: Body, b2: Body) {
        let (id1, id2) = (self.body_id(b1), self.body_id(b2));
        // SAFETY: live world and bodies; a null group makes a standalone
        // joint, destroyed by World::drop; dJointSetFixed records the
        // bodies' relative pose, after they are attached.
        let j = unsafe {
            let j = sys::dJointCreateFixed(self.world.id, std::ptr::null_mut());
            sys::dJointAttach(j, id1, id2);
            sys::dJointSetFixed(j);
            j
        };
        created();
        self.world.joints.push(j);
        // Keeps `feedback` in step with `joints` (indexed alike).
        self.world
            .feedback
            .push(Box::new(sys::dJointFeedback::default()));
    }

    pub fn joint_count(&self) -> usize {
        self.world.joints.len()
    }

    /// Friction on hinge `j`: a motor of one axis, the hinge's, between the
    /// same bodies, that holds their relative rate about it at zero with at
    /// most `torque` N·m (Coulomb friction, the way ODE's manual suggests:
    /// it holds the joint still until the other torques on it exceed
    /// `torque`, then resists with `torque`).
    pub fn add_friction(&mut self, j: Joint, torque: f64) {
        let hinge = self.joint_id(j);
        let axis = self.hinge_axis(j);
        // SAFETY: live world and hinge; the motor joins the hinge's own
        // bodies (read from it) and is, like every joint here, standalone
        // and destroyed by World::drop. Axis mode 1 fixes the axis to the
        // first body, as the hinge's is; one axis in the user mode.
        let m = unsafe {
            let b1 = sys::dJointGetBody(hinge, 0);
            let b2 = sys::dJointGetBody(hinge, 1);
            let m = sys::dJointCreateAMotor(self.world.id, std::ptr::null_mut());
            sys::dJointAttach(m, b1, b2);
            sys::dJointSetAMotorNumAxes(m, 1);
            sys::dJointSetAMotorAxis(m, 0, 1, axis[0], axis[1], axis[2]);
            sys::dJointSetAMotorParam(m, sys::dParamVel, 0.0);
            sys::dJointSetAMotorParam(m, sys::dParamFMax, torque);
            m
        };
        created();
        self.world.joints.push(m);
        // Keeps `feedback` in step with `joints` (indexed alike).
        self.world
            .feedback
            .push(Box::new(sys::dJointFeedback::default()));
    }

    #[inline]
    fn joint_id(&self, j: Joint) -> sys::dJointID {
        self.world.joints[j.index()]
    }

    #[inline]
    pub fn set_hinge_param(&mut self, j: Joint, p: Param, value: f64) {
        // SAFETY: live hinge joint; the parameter is one of the first group.
        unsafe { sys::dJointSetHingeParam(self.joint_id(j), p.raw(), value) };
    }

    pub fn hinge_param(&self, j: Joint, p: Param) -> f64 {
        // SAFETY: live hinge joint.
        unsafe { sys::dJointGetHingeParam(self.joint_id(j), p.raw()) }
    }

    /// Angle, rad, in (−π, π].
    #[inline]
    pub fn hinge_angle(&self, j: Joint) -> f64 {
        // SAFETY: live hinge joint.
        unsafe { sys::dJointGetHingeAngle(self.joint_id(j)) }
    }

    /// Angular rate, rad/s.
    #[inline]
    pub fn hinge_rate(&self, j: Joint) -> f64 {
        // SAFETY: live hinge joint.
        unsafe { sys::dJointGetHingeAngleRate(self.joint_id(j)) }
    }

    /// Axis in world coordinates.
    pub fn hinge_axis(&self, j: Joint) -> [f64; 3] {
        let mut out = [0.0; 4];
        // SAFETY: live hinge; `out` holds a dVector3.
        unsafe { sys::dJointGetHingeAxis(self.joint_id(j), out.as_mut_ptr()) };
        [out[0], out[1], out[2]]
    }

    /// The anchor as seen from body 1 and from body 2; they drift apart when
    /// the constraint is violated, so their distance measures joint error.
    pub fn hinge_anchors(&self, j: Joint) -> ([f64; 3], [f64; 3]) {
        let mut a = [0.0; 4];
        let mut b = [0.0; 4];
        // SAFETY: live hinge; both outputs hold a dVector3.
        unsafe {
            sys::dJointGetHingeAnchor(self.joint_id(j), a.as_mut_ptr());
            sys::dJointGetHingeAnchor2(self.joint_id(j), b.as_mut_ptr());
        }
        ([a[0], a[1], a[2]], [b[0], b[1], b[2]])
    }

    /// Asks ODE to record this joint's forces every step (see [`Sim::feedback`]).
    /// Recording costs a few percent of a step for a robot's worth of joints:
    /// switch it on only for the steps whose forces are read.
    pub fn enable_feedback(&mut self, j: Joint) {
        let id = self.joint_id(j);
        let fb: *mut sys::dJointFeedback = &mut *self.world.feedback[j.index()];
        // SAFETY: the box is owned by the world and freed only after the joint
        // is destroyed (World::drop), so ODE never writes to a freed address;
        // the box itself never moves even when the Vec grows.
        unsafe { sys::dJointSetFeedback(id, fb) };
    }

    /// Stops recording this joint's forces (the last ones stay readable).
    pub fn disable_feedback(&mut self, j: Joint) {
        let id = self.joint_id(j);
        // SAFETY: live joint; a null feedback pointer turns recording off.
        unsafe { sys::dJointSetFeedback(id, std::ptr::null_mut()) };
    }

    /// The forces of the last step, if feedback was enabled for `j`.
    pub fn feedback(&self, j: Joint) -> Feedback {
        let f = &self.world.feedback[j.index()];
        Feedback {
            force1: [f.f1[0], f.f1[1], f.f1[2]],
            torque1: [f.t1[0], f.t1[1], f.t1[2]],
            force2: [f.f2[0], f.f2[1], f.f2[2]],
            torque2: [f.t2[0], f.t2[1], f.t2[2]],
        }
    }

    // ---- geoms ------------------------------------------------------------

    fn push_geom(&mut self, g: sys::dGeomID, body: Option<Body>) -> Geom {
        created();
        let index = self.space.geoms.len();
        // SAFETY: live geom; the data slot holds our index + 1 (never
        // dereferenced, only read back in the near callback).
        unsafe { sys::dGeomSetData(g, (index + 1) as *mut c_void) };
        self.space.geoms.push(g);
        self.space.geom_bodies.push(body);
        Geom(index as u32)
    }

    fn attach(&self, g: sys::dGeomID, body: Body, offset: [f64; 3]) {
        // SAFETY: live geom and body of this Sim; a placeable geom (box/sphere).
        unsafe {
            sys::dGeomSetBody(g, self.body_id(body));
            sys::dGeomSetOffsetPosition(g, offset[0], offset[1], offset[2]);
        }
    }

    /// A static plane `n·p = d` (n need not be normalised).
    pub fn add_plane(&mut self, normal: [f64; 3], d: f64) -> Geom {
        // SAFETY: live space.
        let g = unsafe { sys::dCreatePlane(self.space.id, normal[0], normal[1], normal[2], d) };
        self.push_geom(g, None)
    }

    /// A static box of side lengths `size`, centred at `pos`, turned by `rot`
    /// (row-major, box axes to world).
    pub fn add_static_box(&mut self, size: [f64; 3], pos: [f64; 3], rot: [[f64; 3]; 3]) -> Geom {
        // SAFETY: live space.
        let g = unsafe { sys::dCreateBox(self.space.id, size[0], size[1], size[2]) };
        place(g, pos, rot);
        self.push_geom(g, None)
    }

    /// A static heightfield: `heights[j * nx + i]` is the ground's height
    /// (m, world z) at x = x0 + i·dx, y = y0 + j·dy, for `nx` × `ny`
    /// samples (each at least 2), planes between. Below it the ground is
    /// solid for `thickness` m.
    pub fn add_heightfield(
        &mut self,
        origin: [f64; 2],
        spacing: [f64; 2],
        samples: [usize; 2],
        heights: &[f64],
        thickness: f64,
    ) -> Result<Geom, OdeError> {
        let [nx, ny] = samples;
        let ok = nx >= 2
            && ny >= 2
            && heights.len() == nx * ny
            && spacing.iter().all(|s| *s > 0.0 && s.is_finite())
            && heights.iter().all(|h| h.is_finite())
            && i32::try_from(nx.max(ny)).is_ok();
        if !ok {
            return Err(OdeError::Invalid("heightfield samples"));
        }
        // ODE's heightfield lies in its local x–z plane with height along
        // local y, centred on its position: local x is world x and local z is
        // world −y, so sample (i, k) along local (x, z) is world sample
        // (i, ny − 1 − k).
        let mut local = Vec::with_capacity(nx * ny);
        for k in 0..ny {
            local.extend_from_slice(&heights[(ny - 1 - k) * nx..(ny - k) * nx]);
        }
        let (w, d) = (spacing[0] * (nx - 1) as f64, spacing[1] * (ny - 1) as f64);
        let (lo, hi) = heights
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &h| {
                (lo.min(h), hi.max(h))
            });
        // SAFETY: allocation has no precondition.
        let data = unsafe { sys::dGeomHeightfieldDataCreate() };
        created();
        let data = HeightfieldData { id: data };
        // SAFETY: live data; `local` holds nx·ny doubles, copied by ODE
        // (copy flag 1) before the call returns; sizes checked above.
        unsafe {
            sys::dGeomHeightfieldDataBuildDouble(
                data.id,
                local.as_ptr(),
                1,
                w,
                d,
                nx as i32,
                ny as i32,
                1.0,
                0.0,
                thickness,
                0,
            );
            sys::dGeomHeightfieldDataSetBounds(data.id, lo, hi);
        }
        // SAFETY: live space and data; placeable, so it can be turned.
        let g = unsafe { sys::dCreateHeightfield(self.space.id, data.id, 1) };
        self.heightfields.push(data);
        let centre = [origin[0] + w / 2.0, origin[1] + d / 2.0, 0.0];
        // Columns: local x → world x, local y → world z, local z → world −y.
        place(
            g,
            centre,
            [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
        );
        Ok(self.push_geom(g, None))
    }

    /// A box attached to `body`, centred at `offset` in the body's frame.
    pub fn add_box(&mut self, size: [f64; 3], body: Body, offset: [f64; 3]) -> Geom {
        // SAFETY: live space.
        let g = unsafe { sys::dCreateBox(self.space.id, size[0], size[1], size[2]) };
        self.attach(g, body, offset);
        self.push_geom(g, Some(body))
    }

    /// A sphere attached to `body`, centred at `offset` in the body's frame.
    pub fn add_sphere(&mut self, radius: f64, body: Body, offset: [f64; 3]) -> Geom {
        // SAFETY: live space.
        let g = unsafe { sys::dCreateSphere(self.space.id, radius) };
        self.attach(g, body, offset);
        self.push_geom(g, Some(body))
    }

    pub fn geom_count(&self) -> usize {
        self.space.geoms.len()
    }

    /// The body a geom is attached to (`None` for static geoms).
    pub fn geom_body(&self, g: Geom) -> Option<Body> {
        self.space.geom_bodies[g.index()]
    }

    /// World position of a placeable geom's centre.
    pub fn geom_position(&self, g: Geom) -> [f64; 3] {
        // SAFETY: live placeable geom; read at once.
        unsafe { v3(sys::dGeomGetPosition(self.space.geoms[g.index()])) }
    }

    // ---- collision and stepping -------------------------------------------

    /// Finds the contacts of this step. For every pair of geoms whose bounding
    /// boxes overlap, `surface(g1, g2)` says whether they may touch (`None`:
    /// ignore the pair) and with which surface; each contact point becomes a
    /// contact joint until the next [`Sim::step`], and a copy stays readable in
    /// [`Sim::contacts`] until the next `collide`. Returns the number of points.
    ///
    /// A panic in `surface` stops collision and resumes after `dSpaceCollide`
    /// has returned.
    pub fn collide<F>(&mut self, mut surface: F) -> usize
    where
        F: FnMut(Geom, Geom) -> Option<Surface>,
    {
        self.found.clear();
        let mut ctx = CollideCtx {
            surface: &mut surface,
            world: self.world.id,
            group: self.contacts.id,
            found: &mut self.found,
            scratch: &mut self.scratch,
            panic: None,
        };
        let data: *mut CollideCtx<'_, F> = &mut ctx;
        // SAFETY: `data` points at `ctx`, alive for the whole call and used
        // only by `near_callback::<F>`, whose type matches. The callback never
        // unwinds (catch_unwind inside).
        unsafe { sys::dSpaceCollide(self.space.id, data.cast(), near_callback::<F>) };
        if let Some(payload) = ctx.panic.take() {
            resume_unwind(payload);
        }
        self.found.len()
    }

    /// Contacts found by the last [`Sim::collide`].
    pub fn contacts(&self) -> &[Contact] {
        &self.found
    }

    /// Advances the world by `dt` seconds, then empties the contact group.
    pub fn step(&mut self, dt: f64) -> Result<(), OdeError> {
        let ok = match self.solver {
            Solver::Quick => {
                // A poisoned lock only means another thread panicked
                // mid-step; the seed it guards is still a plain number.
                let _turn = STEP_LOCK.lock().unwrap_or_else(|e| e.into_inner());
                // SAFETY: live world; ODE's per-thread data is held by
                // `_thread`; the seed calls only read and write ODE's global
                // seed, which the lock makes ours for the duration of the step.
                unsafe {
                    sys::dRandSetSeed(self.seed);
                    let ok = sys::dWorldQuickStep(self.world.id, dt);
                    self.seed = sys::dRandGetSeed();
                    ok
                }
            }
            // SAFETY: live world; ODE's per-thread data is held by `_thread`;
            // dWorldStep reads no global state (no random numbers), and this
            // world is stepped by this thread alone (`Sim` is !Send).
            Solver::Exact => unsafe { sys::dWorldStep(self.world.id, dt) },
        };
        // SAFETY: live group; its contact joints are no longer needed.
        unsafe { sys::dJointGroupEmpty(self.contacts.id) };
        if ok == 0 {
            Err(OdeError::StepFailed)
        } else {
            Ok(())
        }
    }
}

struct CollideCtx<'a, F> {
    surface: &'a mut F,
    world: sys::dWorldID,
    group: sys::dJointGroupID,
    found: &'a mut Vec<Contact>,
    scratch: &'a mut [sys::dContactGeom; MAX_CONTACTS_PER_PAIR],
    panic: Option<Box<dyn Any + Send + 'static>>,
}

fn geom_of(g: sys::dGeomID) -> Geom {
    // SAFETY: every geom of a Sim has its index + 1 in its data slot.
    let data = unsafe { sys::dGeomGetData(g) } as usize;
    Geom(data as u32 - 1)
}

unsafe extern "C" fn near_callback<F>(data: *mut c_void, o1: sys::dGeomID, o2: sys::dGeomID)
where
    F: FnMut(Geom, Geom) -> Option<Surface>,
{
    // SAFETY: `data` is the CollideCtx<F> that Sim::collide passed in, alive
    // and not otherwise borrowed while dSpaceCollide runs.
    let ctx = unsafe { &mut *data.cast::<CollideCtx<'_, F>>() };
    if ctx.panic.is_some() {
        return;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        let (g1, g2) = (geom_of(o1), geom_of(o2));
        let Some(s) = (ctx.surface)(g1, g2) else {
            return;
        };
        // SAFETY: o1/o2 are live geoms of this space; `scratch` holds
        // MAX_CONTACTS_PER_PAIR dContactGeom, and the stride is its size.
        let n = unsafe {
            sys::dCollide(
                o1,
                o2,
                MAX_CONTACTS_PER_PAIR as i32,
                ctx.scratch.as_mut_ptr(),
                std::mem::size_of::<sys::dContactGeom>() as i32,
            )
        };
        // SAFETY: live geoms; null for static ones, which dJointAttach accepts.
        let (b1, b2) = unsafe { (sys::dGeomGetBody(o1), sys::dGeomGetBody(o2)) };
        for cg in &ctx.scratch[..n.max(0) as usize] {
            let contact = sys::dContact {
                surface: sys::dSurfaceParameters {
                    mode: sys::dContactApprox1 | sys::dContactSoftERP | sys::dContactSoftCFM,
                    mu: s.mu,
                    soft_erp: s.soft_erp,
                    soft_cfm: s.soft_cfm,
                    ..Default::default()
                },
                geom: *cg,
                fdir1: [0.0; 4],
            };
            // SAFETY: live world and group; ODE copies `contact`. The joint
            // dies when the group is emptied after the step.
            unsafe {
                let j = sys::dJointCreateContact(ctx.world, ctx.group, &contact);
                sys::dJointAttach(j, b1, b2);
            }
            ctx.found.push(Contact {
                geom1: g1,
                geom2: g2,
                pos: [cg.pos[0], cg.pos[1], cg.pos[2]],
                normal: [cg.normal[0], cg.normal[1], cg.normal[2]],
                depth: cg.depth,
            });
        }
    }));
    if let Err(payload) = result {
        ctx.panic = Some(payload);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn init_twice_is_harmless() {
        assert_eq!(init(), Ok(()));
        assert_eq!(init(), Ok(()));
        assert!(configuration().contains("ODE_double_precision"));
    }

    #[test]
    fn box_mass_matches_formula() {
        let m = Mass::solid_box(2.0, 1.0, 2.0, 3.0);
        assert_eq!(m.kg(), 2.0);
        // Ixx = m (ly² + lz²) / 12
        assert!((m.0.I[0] - 2.0 * (4.0 + 9.0) / 12.0).abs() < 1e-12);
        assert!(m.is_valid());
    }
}

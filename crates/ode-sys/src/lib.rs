//! Raw declarations for the parts of the Open Dynamics Engine 0.16 that
//! gaitscript uses, written by hand against `/usr/include/ode/*.h` for a
//! double-precision build (`dReal = f64`). Nothing here is safe to call
//! without reading ODE's manual; the `ode` crate is the safe face.
//!
//! The precision is checked at run time by the `ode` crate with
//! `dCheckConfiguration("ODE_double_precision")`, because a single-precision
//! libode would link fine and then corrupt every struct below.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]
#![allow(clippy::missing_safety_doc)]
#![deny(clippy::undocumented_unsafe_blocks)]

use std::os::raw::{c_char, c_int, c_uint, c_void};

pub type dReal = f64;
pub type dVector3 = [dReal; 4];
pub type dVector4 = [dReal; 4];
pub type dMatrix3 = [dReal; 12];
pub type dQuaternion = [dReal; 4];

macro_rules! opaque {
    ($($name:ident => $id:ident),* $(,)?) => {$(
        #[repr(C)]
        pub struct $name {
            _private: [u8; 0],
        }
        pub type $id = *mut $name;
    )*};
}
opaque!(
    dxWorld => dWorldID,
    dxSpace => dSpaceID,
    dxBody => dBodyID,
    dxGeom => dGeomID,
    dxJoint => dJointID,
    dxJointGroup => dJointGroupID,
    dxThreadingImplementation => dThreadingImplementationID,
    dThreadingFunctionsInfo => dThreadingFunctionsInfoPtr,
    dxHeightfieldData => dHeightfieldDataID,
);

#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct dMass {
    pub mass: dReal,
    pub c: dVector3,
    pub I: dMatrix3,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct dJointFeedback {
    pub f1: dVector3,
    pub t1: dVector3,
    pub f2: dVector3,
    pub t2: dVector3,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct dSurfaceParameters {
    pub mode: c_int,
    pub mu: dReal,
    pub mu2: dReal,
    pub rho: dReal,
    pub rho2: dReal,
    pub rhoN: dReal,
    pub bounce: dReal,
    pub bounce_vel: dReal,
    pub soft_erp: dReal,
    pub soft_cfm: dReal,
    pub motion1: dReal,
    pub motion2: dReal,
    pub motionN: dReal,
    pub slip1: dReal,
    pub slip2: dReal,
}

#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct dContactGeom {
    pub pos: dVector3,
    pub normal: dVector3,
    pub depth: dReal,
    pub g1: dGeomID,
    pub g2: dGeomID,
    pub side1: c_int,
    pub side2: c_int,
}

impl Default for dContactGeom {
    fn default() -> Self {
        dContactGeom {
            pos: [0.0; 4],
            normal: [0.0; 4],
            depth: 0.0,
            g1: std::ptr::null_mut(),
            g2: std::ptr::null_mut(),
            side1: 0,
            side2: 0,
        }
    }
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct dContact {
    pub surface: dSurfaceParameters,
    pub geom: dContactGeom,
    pub fdir1: dVector3,
}

pub type dNearCallback = unsafe extern "C" fn(data: *mut c_void, o1: dGeomID, o2: dGeomID);

// Joint parameters (common.h, first group).
pub const dParamLoStop: c_int = 0;
pub const dParamHiStop: c_int = 1;
pub const dParamVel: c_int = 2;
pub const dParamLoVel: c_int = 3;
pub const dParamHiVel: c_int = 4;
pub const dParamFMax: c_int = 5;
pub const dParamFudgeFactor: c_int = 6;
pub const dParamBounce: c_int = 7;
pub const dParamCFM: c_int = 8;
pub const dParamStopERP: c_int = 9;
pub const dParamStopCFM: c_int = 10;
pub const dParamSuspensionERP: c_int = 11;
pub const dParamSuspensionCFM: c_int = 12;
pub const dParamERP: c_int = 13;

// Contact surface modes (contact.h).
pub const dContactMu2: c_int = 0x001;
pub const dContactFDir1: c_int = 0x002;
pub const dContactBounce: c_int = 0x004;
pub const dContactSoftERP: c_int = 0x008;
pub const dContactSoftCFM: c_int = 0x010;
pub const dContactApprox1: c_int = 0x7000;

// odeinit.h
pub const dAllocateMaskAll: c_uint = !0;

#[link(name = "ode")]
extern "C" {
    // odeinit.h
    pub fn dInitODE2(uiInitFlags: c_uint) -> c_int;
    pub fn dAllocateODEDataForThread(uiAllocateFlags: c_uint) -> c_int;
    pub fn dCleanupODEAllDataForThread();
    pub fn dCheckConfiguration(token: *const c_char) -> c_int;
    pub fn dGetConfiguration() -> *const c_char;

    // misc.h: the random generator QuickStep uses to reorder constraints.
    // Its seed is one process-wide static.
    pub fn dRandGetSeed() -> std::os::raw::c_ulong;
    pub fn dRandSetSeed(s: std::os::raw::c_ulong);

    // objects.h: world
    pub fn dWorldCreate() -> dWorldID;
    pub fn dWorldDestroy(w: dWorldID);
    pub fn dWorldSetGravity(w: dWorldID, x: dReal, y: dReal, z: dReal);
    pub fn dWorldSetERP(w: dWorldID, erp: dReal);
    pub fn dWorldSetCFM(w: dWorldID, cfm: dReal);
    pub fn dWorldSetQuickStepNumIterations(w: dWorldID, num: c_int);
    pub fn dWorldSetContactSurfaceLayer(w: dWorldID, depth: dReal);
    pub fn dWorldSetContactMaxCorrectingVel(w: dWorldID, vel: dReal);
    pub fn dWorldSetAutoDisableFlag(w: dWorldID, do_auto_disable: c_int);
    pub fn dWorldStep(w: dWorldID, stepsize: dReal) -> c_int;
    pub fn dWorldQuickStep(w: dWorldID, stepsize: dReal) -> c_int;
    pub fn dWorldSetStepThreadingImplementation(
        w: dWorldID,
        functions_info: *const dThreadingFunctionsInfo,
        threading_impl: dThreadingImplementationID,
    );

    // threading_impl.h
    pub fn dThreadingAllocateSelfThreadedImplementation() -> dThreadingImplementationID;
    pub fn dThreadingImplementationGetFunctions(
        impl_: dThreadingImplementationID,
    ) -> *const dThreadingFunctionsInfo;
    pub fn dThreadingImplementationShutdownProcessing(impl_: dThreadingImplementationID);
    pub fn dThreadingFreeImplementation(impl_: dThreadingImplementationID);

    // objects.h: bodies
    pub fn dBodyCreate(w: dWorldID) -> dBodyID;
    pub fn dBodyDestroy(b: dBodyID);
    pub fn dBodySetPosition(b: dBodyID, x: dReal, y: dReal, z: dReal);
    pub fn dBodySetRotation(b: dBodyID, R: *const dReal);
    pub fn dBodySetLinearVel(b: dBodyID, x: dReal, y: dReal, z: dReal);
    pub fn dBodySetAngularVel(b: dBodyID, x: dReal, y: dReal, z: dReal);
    pub fn dBodyGetPosition(b: dBodyID) -> *const dReal;
    pub fn dBodyGetRotation(b: dBodyID) -> *const dReal;
    pub fn dBodyGetQuaternion(b: dBodyID) -> *const dReal;
    pub fn dBodyGetLinearVel(b: dBodyID) -> *const dReal;
    pub fn dBodyGetAngularVel(b: dBodyID) -> *const dReal;
    pub fn dBodySetMass(b: dBodyID, mass: *const dMass);
    pub fn dBodyGetMass(b: dBodyID, mass: *mut dMass);
    pub fn dBodyAddForce(b: dBodyID, fx: dReal, fy: dReal, fz: dReal);
    pub fn dBodyGetRelPointPos(b: dBodyID, px: dReal, py: dReal, pz: dReal, result: *mut dReal);

    // mass.h
    pub fn dMassSetZero(m: *mut dMass);
    pub fn dMassCheck(m: *const dMass) -> c_int;
    pub fn dMassSetParameters(
        m: *mut dMass,
        themass: dReal,
        cgx: dReal,
        cgy: dReal,
        cgz: dReal,
        I11: dReal,
        I22: dReal,
        I33: dReal,
        I12: dReal,
        I13: dReal,
        I23: dReal,
    );
    pub fn dMassSetBoxTotal(m: *mut dMass, total_mass: dReal, lx: dReal, ly: dReal, lz: dReal);
    pub fn dMassSetSphereTotal(m: *mut dMass, total_mass: dReal, radius: dReal);
    pub fn dMassSetCapsuleTotal(
        m: *mut dMass,
        total_mass: dReal,
        direction: c_int,
        radius: dReal,
        length: dReal,
    );

    // objects.h: joints
    pub fn dJointCreateHinge(w: dWorldID, group: dJointGroupID) -> dJointID;
    pub fn dJointCreateContact(w: dWorldID, group: dJointGroupID, c: *const dContact) -> dJointID;
    pub fn dJointDestroy(j: dJointID);
    pub fn dJointAttach(j: dJointID, body1: dBodyID, body2: dBodyID);
    pub fn dJointGetBody(j: dJointID, index: c_int) -> dBodyID;
    pub fn dJointCreateFixed(w: dWorldID, group: dJointGroupID) -> dJointID;
    pub fn dJointCreateAMotor(w: dWorldID, group: dJointGroupID) -> dJointID;
    pub fn dJointSetAMotorNumAxes(j: dJointID, num: c_int);
    pub fn dJointSetAMotorAxis(j: dJointID, anum: c_int, rel: c_int, x: dReal, y: dReal, z: dReal);
    pub fn dJointSetAMotorParam(j: dJointID, parameter: c_int, value: dReal);
    pub fn dJointSetFixed(j: dJointID);
    pub fn dJointSetFeedback(j: dJointID, fb: *mut dJointFeedback);
    pub fn dJointSetHingeAnchor(j: dJointID, x: dReal, y: dReal, z: dReal);
    pub fn dJointSetHingeAxis(j: dJointID, x: dReal, y: dReal, z: dReal);
    pub fn dJointSetHingeParam(j: dJointID, parameter: c_int, value: dReal);
    pub fn dJointGetHingeParam(j: dJointID, parameter: c_int) -> dReal;
    pub fn dJointGetHingeAngle(j: dJointID) -> dReal;
    pub fn dJointGetHingeAngleRate(j: dJointID) -> dReal;
    pub fn dJointGetHingeAxis(j: dJointID, result: *mut dReal);
    pub fn dJointGetHingeAnchor(j: dJointID, result: *mut dReal);
    pub fn dJointGetHingeAnchor2(j: dJointID, result: *mut dReal);
    pub fn dJointGroupCreate(max_size: c_int) -> dJointGroupID;
    pub fn dJointGroupDestroy(g: dJointGroupID);
    pub fn dJointGroupEmpty(g: dJointGroupID);

    // collision_space.h
    pub fn dSimpleSpaceCreate(space: dSpaceID) -> dSpaceID;
    pub fn dHashSpaceCreate(space: dSpaceID) -> dSpaceID;
    pub fn dSpaceDestroy(s: dSpaceID);
    pub fn dSpaceSetCleanup(s: dSpaceID, mode: c_int);
    pub fn dSpaceGetNumGeoms(s: dSpaceID) -> c_int;
    pub fn dSpaceCollide(space: dSpaceID, data: *mut c_void, callback: dNearCallback);

    // collision.h
    pub fn dGeomDestroy(g: dGeomID);
    pub fn dGeomSetData(g: dGeomID, data: *mut c_void);
    pub fn dGeomGetData(g: dGeomID) -> *mut c_void;
    pub fn dGeomSetBody(g: dGeomID, b: dBodyID);
    pub fn dGeomGetBody(g: dGeomID) -> dBodyID;
    pub fn dGeomSetOffsetPosition(g: dGeomID, x: dReal, y: dReal, z: dReal);
    pub fn dGeomGetPosition(g: dGeomID) -> *const dReal;
    pub fn dCollide(
        o1: dGeomID,
        o2: dGeomID,
        flags: c_int,
        contact: *mut dContactGeom,
        skip: c_int,
    ) -> c_int;
    pub fn dCreatePlane(space: dSpaceID, a: dReal, b: dReal, c: dReal, d: dReal) -> dGeomID;
    pub fn dCreateBox(space: dSpaceID, lx: dReal, ly: dReal, lz: dReal) -> dGeomID;
    pub fn dCreateSphere(space: dSpaceID, radius: dReal) -> dGeomID;
    pub fn dCreateCapsule(space: dSpaceID, radius: dReal, length: dReal) -> dGeomID;
    pub fn dGeomSetPosition(g: dGeomID, x: dReal, y: dReal, z: dReal);
    pub fn dGeomSetRotation(g: dGeomID, r: *const dReal);

    // heightfield.h
    pub fn dGeomHeightfieldDataCreate() -> dHeightfieldDataID;
    pub fn dGeomHeightfieldDataDestroy(d: dHeightfieldDataID);
    pub fn dGeomHeightfieldDataBuildDouble(
        d: dHeightfieldDataID,
        height_data: *const f64,
        copy_height_data: c_int,
        width: dReal,
        depth: dReal,
        width_samples: c_int,
        depth_samples: c_int,
        scale: dReal,
        offset: dReal,
        thickness: dReal,
        wrap: c_int,
    );
    pub fn dGeomHeightfieldDataSetBounds(d: dHeightfieldDataID, min: dReal, max: dReal);
    pub fn dCreateHeightfield(
        space: dSpaceID,
        data: dHeightfieldDataID,
        placeable: c_int,
    ) -> dGeomID;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The struct sizes ODE 0.16 has in double precision (checked against
    /// `sizeof` from a C program compiled with the system headers).
    #[test]
    fn struct_layouts_match_double_precision_headers() {
        assert_eq!(std::mem::size_of::<dMass>(), 8 * (1 + 4 + 12));
        assert_eq!(std::mem::size_of::<dJointFeedback>(), 8 * 16);
        assert_eq!(std::mem::size_of::<dSurfaceParameters>(), 8 + 8 * 14);
        assert_eq!(std::mem::size_of::<dContactGeom>(), 8 * 9 + 16 + 8);
        assert_eq!(std::mem::size_of::<dContact>(), 120 + 96 + 32);
    }
}

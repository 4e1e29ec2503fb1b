//! C-ABI harness: calls the exported functions of the rlib directly (the same code as
//! IlcController.so), with `test_support::c_abi`'s log (the importer's logger) collecting
//! messages.

use fmi_sys::fmi2::*;
use std::ffi::CString;

pub use test_support::c_abi::{file_uri, Sink, ERROR, OK};

/// An instance with its logger environment.
pub struct Fmu {
    /// The component.
    pub c: fmi2Component,
    /// The instance's log.
    pub env: Box<Sink>,
}

impl Fmu {
    /// Instantiates with `resources` (a URI) or NULL; `None` if fmi2Instantiate failed.
    pub fn new(resources: Option<&str>) -> Result<Self, Vec<String>> {
        let env = Sink::new();
        let functions = env.callbacks();
        let guid = CString::new(ilc_controller_fmu::description::guid()).unwrap();
        let uri = resources.map(|r| CString::new(r).unwrap());
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            ilc_controller_fmu::model::fmi2Instantiate(
                c"ctrl".as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ref().map_or(std::ptr::null(), |u| u.as_ptr()),
                &*functions,
                0,
                0,
            )
        };
        if c.is_null() {
            return Err(env.messages());
        }
        Ok(Self { c, env })
    }

    /// Value reference of `name`.
    pub fn vr(name: &str) -> u32 {
        ilc_controller_fmu::variables::by_name(name).expect(name).0
    }

    /// fmi2SetReal of named variables.
    pub fn set(&self, names: &[&str], values: &[f64]) -> fmi2Status {
        let vrs: Vec<u32> = names.iter().map(|n| Self::vr(n)).collect();
        // SAFETY: arrays of equal length.
        unsafe {
            ilc_controller_fmu::model::fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        }
    }

    /// fmi2GetReal of named variables.
    pub fn get(&self, names: &[&str]) -> Result<Vec<f64>, fmi2Status> {
        let vrs: Vec<u32> = names.iter().map(|n| Self::vr(n)).collect();
        let mut out = vec![0.0; vrs.len()];
        // SAFETY: arrays of equal length.
        let status = unsafe {
            ilc_controller_fmu::model::fmi2GetReal(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                out.as_mut_ptr(),
            )
        };
        if status == OK {
            Ok(out)
        } else {
            Err(status)
        }
    }

    /// fmi2GetInteger of one named variable (an Enumeration).
    pub fn get_integer(&self, name: &str) -> Result<i32, fmi2Status> {
        let vr = Self::vr(name);
        let mut out = 0;
        // SAFETY: one value reference and one value.
        let status = unsafe { ilc_controller_fmu::model::fmi2GetInteger(self.c, &vr, 1, &mut out) };
        if status == OK {
            Ok(out)
        } else {
            Err(status)
        }
    }

    /// fmi2SetInteger of one named variable (an Enumeration).
    pub fn set_integer(&self, name: &str, value: i32) -> fmi2Status {
        let vr = Self::vr(name);
        // SAFETY: one value reference and one value.
        unsafe { ilc_controller_fmu::model::fmi2SetInteger(self.c, &vr, 1, &value) }
    }

    /// Setup, enter and exit initialization; the status of the exit.
    pub fn initialize(&self) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe {
            assert_eq!(
                ilc_controller_fmu::model::fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0),
                OK
            );
            assert_eq!(
                ilc_controller_fmu::model::fmi2EnterInitializationMode(self.c),
                OK
            );
            ilc_controller_fmu::model::fmi2ExitInitializationMode(self.c)
        }
    }

    /// fmi2DoStep.
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { ilc_controller_fmu::model::fmi2DoStep(self.c, t, h, 1) }
    }

    /// The logged messages so far.
    pub fn messages(&self) -> Vec<String> {
        self.env.messages()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: freed once.
        unsafe { ilc_controller_fmu::model::fmi2FreeInstance(self.c) }
    }
}

//! Platform and version, debug logging, creation and destruction, initialization,
//! termination and reset.
#![allow(non_snake_case)] // the C names of FMI functions

use super::*;

// ---------------------------------------------------------------------------------------
// Inquire platform and version, logging

/// `fmi2GetTypesPlatform`: `"default"`.
pub fn fmi2GetTypesPlatform() -> *const c_char {
    fmi2TypesPlatform.as_ptr().cast()
}

/// `fmi2GetVersion`: `"2.0"`.
pub fn fmi2GetVersion() -> *const c_char {
    fmi2Version.as_ptr().cast()
}

/// `fmi2SetDebugLogging`: with `loggingOn` and no categories all categories are logged,
/// with categories exactly those; without `loggingOn` nothing is logged.
///
/// # Safety
/// `categories` must hold `nCategories` C strings (or NULL entries, which are rejected).
pub unsafe fn fmi2SetDebugLogging<M: Model>(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    call::<M>(
        c,
        Function::SetDebugLogging,
        || format!("loggingOn = {loggingOn}, nCategories = {nCategories}"),
        |_, logger| {
            // SAFETY: the caller passes nCategories strings.
            let names = unsafe { input(categories, nCategories, "categories") }?;
            let mut selected = Vec::with_capacity(names.len());
            for (i, &name) in names.iter().enumerate() {
                if name.is_null() {
                    return Err(Failure::error(format!("categories[{i}] is NULL")));
                }
                // SAFETY: a non-NULL entry is a NUL-terminated string.
                let name = unsafe { CStr::from_ptr(name) }.to_string_lossy();
                let category = Category::from_name(&name, M::LOG_CATEGORIES).ok_or_else(|| {
                    let known: Vec<&str> = Category::all(M::LOG_CATEGORIES)
                        .map(|(_, c)| c.name)
                        .collect();
                    Failure::error(format!(
                        "categories[{i}] = '{name}' is not a log category of this FMU \
                         (known: {})",
                        known.join(", ")
                    ))
                })?;
                selected.push(category);
            }
            logger.mask.set(boolean(loggingOn), &selected);
            Ok(())
        },
    )
}

// ---------------------------------------------------------------------------------------
// Creation and destruction

/// `fmi2Instantiate`: checks the arguments (instance name, Co-Simulation type, GUID) and
/// returns a new instance, or NULL with the reason logged. The memory callbacks are not used
/// (`canNotUseMemoryManagementFunctions`); the logger is required.
///
/// # Safety
/// Pointer arguments must be NULL or valid as described by the FMI 2.0 standard.
pub unsafe fn fmi2Instantiate<M: Model>(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded from the caller.
        unsafe {
            instantiate::<M>(
                instanceName,
                fmuType,
                fmuGUID,
                fmuResourceLocation,
                functions,
                visible,
                loggingOn,
            )
        }
    }))
    .unwrap_or(ptr::null_mut())
}

/// # Safety
/// As [`fmi2Instantiate`].
unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() || !functions.is_aligned() {
        return ptr::null_mut();
    }
    // SAFETY: checked non-NULL and aligned; the importer passes a valid callback struct.
    let functions = unsafe { *functions };
    if functions.logger.is_none() {
        return ptr::null_mut();
    }
    // SAFETY: a non-NULL instance name is a NUL-terminated string.
    let name = (!instance_name.is_null()).then(|| unsafe { CStr::from_ptr(instance_name) });
    let logger = Logger::new(
        functions.logger,
        functions.componentEnvironment,
        name.unwrap_or(c""),
        boolean(logging_on),
        M::LOG_CATEGORIES,
    );
    let text = |s: fmi2String| {
        // SAFETY: a non-NULL string argument is NUL-terminated.
        (!s.is_null()).then(|| unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
    };
    let shown = |s: &Option<String>| s.as_ref().map_or("NULL".to_owned(), |s| format!("{s:?}"));
    let guid = text(fmu_guid);
    let resources = text(resource_location);
    logger.emit(&Record::info(
        Category::CALLS,
        format!(
            "fmi2Instantiate(instanceName = {}, fmuType = {fmu_type}, fmuGUID = {}, \
             fmuResourceLocation = {}, visible = {visible}, loggingOn = {logging_on})",
            shown(&text(instance_name)),
            shown(&guid),
            shown(&resources)
        ),
    ));
    let fail = |message: String| {
        logger.emit(&Record::error(format!("fmi2Instantiate: {message}")));
        ptr::null_mut()
    };
    let Some(name) = name else {
        return fail("instanceName is NULL".to_owned());
    };
    if name.to_bytes().iter().all(u8::is_ascii_whitespace) {
        return fail("instanceName is empty".to_owned());
    }
    if fmu_type != fmi2Type_fmi2CoSimulation {
        return fail(format!(
            "fmuType = {fmu_type}: this FMU implements only Co-Simulation \
             (fmi2CoSimulation = {fmi2Type_fmi2CoSimulation})"
        ));
    }
    let Some(guid) = guid else {
        return fail("fmuGUID is NULL".to_owned());
    };
    if guid != M::guid() {
        return fail(format!(
            "fmuGUID = {guid} does not match this binary's GUID {} (modelDescription.xml and \
             binary come from different builds)",
            M::guid()
        ));
    }
    let model = match M::instantiate(resources.as_deref()) {
        Ok(model) => model,
        Err(message) => return fail(message),
    };
    match registry::insert(Slot::new(logger, Instance::new(model))) {
        Ok(handle) => ptr::without_provenance_mut(handle),
        Err(slot) => {
            slot.logger.emit(&Record::error(format!(
                "fmi2Instantiate: {} instances of this FMU are live already (the most \
                 one process can hold); free some first",
                registry::CAPACITY
            )));
            ptr::null_mut()
        }
    }
}

/// `fmi2FreeInstance`: releases the instance and its FMU states; NULL or unknown components
/// are ignored.
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2FreeInstance<M: Model>(c: fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Ok(guard) = registry::acquire::<M>(c.addr()) {
            if guard.take_refusal() {
                guard.logger.emit(&refusal_record());
            }
            let slot = guard.free();
            slot.logger.emit(&Record::info(
                Category::CALLS,
                "fmi2FreeInstance()".to_owned(),
            ));
        }
    }));
}

// ---------------------------------------------------------------------------------------
// Initialization, termination, reset

/// `fmi2SetupExperiment`: a defined tolerance goes to [`Model::set_tolerance`], the start
/// time becomes the instance time; a defined stop time is enforced by `fmi2DoStep`.
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2SetupExperiment<M: Model>(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    call::<M>(
        c,
        Function::SetupExperiment,
        || {
            format!(
                "toleranceDefined = {toleranceDefined}, tolerance = {tolerance}, startTime = \
                 {startTime}, stopTimeDefined = {stopTimeDefined}, stopTime = {stopTime}"
            )
        },
        |instance, _| {
            instance.setup_experiment(
                boolean(toleranceDefined).then_some(tolerance),
                startTime,
                boolean(stopTimeDefined).then_some(stopTime),
            )
        },
    )
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2EnterInitializationMode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::EnterInitializationMode, String::new, |i, _| {
        i.enter_initialization_mode()
    })
}

/// `fmi2ExitInitializationMode`: initializes the model; invalid parameters are reported by name.
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2ExitInitializationMode<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::ExitInitializationMode, String::new, |i, _| {
        i.exit_initialization_mode()
    })
}

/// `fmi2Terminate`.
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2Terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::Terminate, String::new, |i, _| i.terminate())
}

/// `fmi2Reset`: back to the state after `fmi2Instantiate`, parameters at their start values.
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2Reset<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::Reset, String::new, |i, _| i.reset())
}

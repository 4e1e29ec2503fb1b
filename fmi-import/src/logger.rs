//! The FMU's logger callback: messages formatted by the C shim (`csrc/logger.c`) arrive here and are
//! forwarded to the `log` crate, kept in a per-instance buffer of recent messages and passed to an
//! optional user hook.
//!
//! Every instance gets its own [`LogContext`]; its address is the `componentEnvironment` given to
//! `fmi2Instantiate`, so each log line carries the instance it came from. Addresses are looked up in
//! a registry of live contexts before use, so a stale or foreign pointer from a misbehaving FMU is
//! ignored instead of dereferenced.

use std::collections::{HashMap, VecDeque};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr};
use std::ops::Deref;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

use super::status::Status;

/// How many recent messages each instance keeps (see [`super::Instance::recent_log`]).
pub const RECENT_LOG_CAPACITY: usize = 64;

/// The `log` target of FMU messages.
pub const LOG_TARGET: &str = "fmu";

/// One message logged by an FMU through the `fmi2CallbackLogger`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogMessage {
    /// The instance name passed by the FMU (normally the name given to `fmi2Instantiate`).
    pub instance: String,
    /// The status the FMU attached to the message.
    pub status: Status,
    /// The FMU's log category (e.g. `logStatusError`); empty if the FMU passed NULL.
    pub category: String,
    /// The formatted message. Longer than 1 MiB messages are cut and end in `" [truncated]"`.
    pub message: String,
}

/// A user callback receiving every message of one instance, called on the thread the FMU logs from.
pub type LogHook = Arc<dyn Fn(&LogMessage) + Send + Sync>;

extern "C" {
    /// The C-variadic logger implemented in `csrc/logger.c`; it formats the message and calls
    /// [`ilcosim_fmi2_log_formatted`].
    fn ilcosim_fmi2_logger(
        component_environment: *mut c_void,
        instance_name: *const c_char,
        status: c_uint,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// The logger to put into `fmi2CallbackFunctions`.
pub(crate) fn callback() -> fmi_sys::fmi2::fmi2CallbackLogger {
    Some(ilcosim_fmi2_logger)
}

/// Per-instance logging state, shared between the instance and the callback.
pub(crate) struct LogContext {
    instance: String,
    hook: Option<LogHook>,
    /// The last [`RECENT_LOG_CAPACITY`] messages.
    recent: Mutex<VecDeque<LogMessage>>,
    /// The number of messages ever received (incremented while `recent` is locked).
    total: AtomicU64,
}

/// A registered [`LogContext`]; dropping it unregisters the context, after which callbacks
/// carrying its address are no longer delivered to it.
pub(crate) struct Registration(Arc<LogContext>);

impl Deref for Registration {
    type Target = LogContext;

    fn deref(&self) -> &LogContext {
        &self.0
    }
}

impl Drop for Registration {
    fn drop(&mut self) {
        registry().remove(&(self.0.environment() as usize));
    }
}

impl LogContext {
    /// Creates the context of instance `instance` and registers it as a live `componentEnvironment`.
    pub(crate) fn register(instance: &str, hook: Option<LogHook>) -> Registration {
        let context = Arc::new(LogContext {
            instance: instance.to_owned(),
            hook,
            recent: Mutex::new(VecDeque::with_capacity(RECENT_LOG_CAPACITY)),
            total: AtomicU64::new(0),
        });
        registry().insert(context.environment() as usize, Arc::clone(&context));
        Registration(context)
    }

    /// The pointer passed as `componentEnvironment`.
    pub(crate) fn environment(&self) -> *mut c_void {
        self as *const LogContext as *mut c_void
    }

    /// The number of messages received so far; pass it to [`LogContext::messages_since`].
    pub(crate) fn mark(&self) -> u64 {
        self.total.load(Ordering::Acquire)
    }

    /// The messages received after `mark` (as far as they are still kept), joined by `"; "`, or
    /// `None` if there were none.
    pub(crate) fn messages_since(&self, mark: u64) -> Option<String> {
        let recent = lock(&self.recent);
        let total = self.total.load(Ordering::Acquire);
        let new = usize::try_from(total.saturating_sub(mark)).unwrap_or(usize::MAX);
        let skip = recent.len().saturating_sub(new);
        let joined = recent
            .iter()
            .skip(skip)
            .map(|m| format!("[{}] {}", m.category, m.message))
            .collect::<Vec<_>>()
            .join("; ");
        (!joined.is_empty()).then_some(joined)
    }

    /// A copy of the recent messages, oldest first.
    pub(crate) fn recent(&self) -> Vec<LogMessage> {
        lock(&self.recent).iter().cloned().collect()
    }

    fn deliver(&self, message: LogMessage) {
        forward_to_log(&message);
        if let Some(hook) = &self.hook {
            // A panicking hook must not unwind into the FMU; the message is still recorded.
            let _ = catch_unwind(AssertUnwindSafe(|| hook(&message)));
        }
        let mut recent = lock(&self.recent);
        if recent.len() == RECENT_LOG_CAPACITY {
            recent.pop_front();
        }
        recent.push_back(message);
        self.total.fetch_add(1, Ordering::AcqRel);
    }
}

/// The importer's logger for a caller that calls an FMU's C functions itself (the C-ABI
/// tests of an FMU): messages are formatted by the same C shim as an [`Instance`]'s and all
/// of them are kept, in order.
///
/// [`Instance`]: crate::Instance
pub struct CallbackLog {
    registration: Registration,
    messages: Arc<Mutex<Vec<LogMessage>>>,
}

impl CallbackLog {
    /// A log for the instance `instance` (the name used when the FMU passes none).
    pub fn new(instance: &str) -> Self {
        let messages = Arc::new(Mutex::new(Vec::new()));
        let kept = Arc::clone(&messages);
        let hook: LogHook = Arc::new(move |m: &LogMessage| lock(&kept).push(m.clone()));
        Self {
            registration: LogContext::register(instance, Some(hook)),
            messages,
        }
    }

    /// The callbacks for `fmi2Instantiate`: this log's logger and `componentEnvironment`,
    /// no memory functions, no `stepFinished`. The log must outlive the instance.
    pub fn callbacks(&self) -> fmi_sys::fmi2::fmi2CallbackFunctions {
        fmi_sys::fmi2::fmi2CallbackFunctions {
            logger: callback(),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: self.registration.environment(),
        }
    }

    /// Everything logged so far.
    pub fn messages(&self) -> Vec<LogMessage> {
        lock(&self.messages).clone()
    }

    /// Removes and returns everything logged so far.
    pub fn take(&self) -> Vec<LogMessage> {
        std::mem::take(&mut *lock(&self.messages))
    }
}

/// Locks a mutex, recovering the data if a panic poisoned it (the data stays consistent).
fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The registry of live contexts, keyed by address.
struct Registry(Mutex<HashMap<usize, Arc<LogContext>>>);

impl Registry {
    fn insert(&self, key: usize, context: Arc<LogContext>) {
        lock(&self.0).insert(key, context);
    }

    fn remove(&self, key: &usize) {
        lock(&self.0).remove(key);
    }

    fn get(&self, key: usize) -> Option<Arc<LogContext>> {
        lock(&self.0).get(&key).cloned()
    }
}

fn registry() -> &'static Registry {
    static REGISTRY: OnceLock<Registry> = OnceLock::new();
    REGISTRY.get_or_init(|| Registry(Mutex::new(HashMap::new())))
}

fn forward_to_log(message: &LogMessage) {
    let level = match message.status {
        Status::Ok | Status::Pending => log::Level::Info,
        Status::Warning | Status::Discard | Status::Unknown(_) => log::Level::Warn,
        Status::Error | Status::Fatal => log::Level::Error,
    };
    if level <= log::max_level() {
        log::logger().log(
            &log::Record::builder()
                .level(level)
                .target(LOG_TARGET)
                .module_path_static(Some(module_path!()))
                .args(format_args!(
                    "{} [{}] {}: {}",
                    message.instance, message.category, message.status, message.message
                ))
                .build(),
        );
    }
}

/// Copies a C string the FMU handed over, replacing invalid UTF-8; NULL becomes `None`.
///
/// # Safety
/// `text` must be NULL or point to a NUL-terminated string.
unsafe fn text(text: *const c_char) -> Option<String> {
    (!text.is_null()).then(|| CStr::from_ptr(text).to_string_lossy().into_owned())
}

/// Called by the C shim with the formatted message. Never unwinds into C.
#[no_mangle]
extern "C" fn ilcosim_fmi2_log_formatted(
    component_environment: *mut c_void,
    instance_name: *const c_char,
    status: c_uint,
    category: *const c_char,
    message: *const c_char,
    truncated: c_int,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the shim passes the FMU's strings (NULL or NUL-terminated) and its own buffer.
        let (instance, category, mut message) =
            unsafe { (text(instance_name), text(category), text(message)) };
        if truncated != 0 {
            message
                .get_or_insert_with(String::new)
                .push_str(" [truncated]");
        }
        let context = registry().get(component_environment as usize);
        let message = LogMessage {
            instance: instance
                .or_else(|| context.as_ref().map(|c| c.instance.clone()))
                .unwrap_or_else(|| "(unnamed instance)".to_owned()),
            status: Status::from_raw(status),
            category: category.unwrap_or_default(),
            message: message.unwrap_or_default(),
        };
        match context {
            Some(context) => context.deliver(message),
            None => forward_to_log(&message),
        }
    }));
}

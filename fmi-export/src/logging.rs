//! Log categories and the importer's logger callback.
//!
//! Messages are collected while an instance is locked and handed to the importer's logger
//! after the lock is released, so a logger that calls back into the FMU cannot deadlock.
//! The logger is a C variadic function; it is always called with the format `"%s"` and the
//! message as its argument, never with text as the format.

use fmi_sys::fmi2::{
    fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status, fmi2Status_fmi2Discard,
    fmi2Status_fmi2Error, fmi2Status_fmi2Fatal, fmi2Status_fmi2OK,
};
use std::ffi::{CStr, CString};
use std::sync::atomic::{AtomicU32, Ordering};

/// A log category declared in modelDescription.xml (`LogCategories`).
#[derive(Debug, PartialEq, Eq)]
pub struct LogCategory {
    /// The category name passed to the logger and to `fmi2SetDebugLogging`.
    pub name: &'static str,
    /// What the category reports (the `description` in `LogCategories`).
    pub description: &'static str,
}

/// The categories every FMU of this framework declares first, in this order.
pub static STANDARD_CATEGORIES: [LogCategory; 3] = [
    LogCategory {
        name: "logStatusError",
        description: "Calls that return fmi2Error or fmi2Fatal, with the reason",
    },
    LogCategory {
        name: "logStatusWarning",
        description: "Calls that return fmi2Warning or fmi2Discard, with the reason",
    },
    LogCategory {
        name: "logCalls",
        description: "Every FMI function call with its arguments",
    },
];

/// Most categories an FMU can declare (standard plus model categories).
pub const MAX_CATEGORIES: usize = 32;

/// A log category by position: the [`STANDARD_CATEGORIES`] first, then the model's own
/// ([`crate::Model::LOG_CATEGORIES`], reached with [`Category::model`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Category(u8);

impl Category {
    /// Calls that return fmi2Error or fmi2Fatal.
    pub const STATUS_ERROR: Self = Self(0);
    /// Calls that return fmi2Warning or fmi2Discard.
    pub const STATUS_WARNING: Self = Self(1);
    /// Every FMI call with its arguments.
    pub const CALLS: Self = Self(2);

    /// The model's category `index` (0-based in [`crate::Model::LOG_CATEGORIES`]).
    pub const fn model(index: u8) -> Self {
        Self(3 + index)
    }

    /// The category's declaration among `STANDARD_CATEGORIES` followed by `extra`.
    pub fn spec(self, extra: &'static [LogCategory]) -> Option<&'static LogCategory> {
        let i = usize::from(self.0);
        STANDARD_CATEGORIES
            .get(i)
            .or_else(|| extra.get(i - STANDARD_CATEGORIES.len()))
    }

    /// All categories of a model with the extra categories `extra`, in declaration order.
    pub fn all(
        extra: &'static [LogCategory],
    ) -> impl Iterator<Item = (Category, &'static LogCategory)> {
        STANDARD_CATEGORIES
            .iter()
            .chain(extra)
            .take(MAX_CATEGORIES)
            .zip(0u8..)
            .map(|(spec, i)| (Self(i), spec))
    }

    /// The category called `name` among the standard and `extra` categories.
    pub fn from_name(name: &str, extra: &'static [LogCategory]) -> Option<Self> {
        Self::all(extra)
            .find(|(_, c)| c.name == name)
            .map(|(c, _)| c)
    }

    fn bit(self) -> u32 {
        1 << self.0
    }
}

/// Which categories are passed to the logger. Atomic so that it can be read after the
/// instance lock is released.
#[derive(Debug)]
pub struct CategoryMask(AtomicU32);

impl CategoryMask {
    /// The mask after `fmi2Instantiate`: with `loggingOn` every category, otherwise only the
    /// error and warning categories (so problems reach the user).
    pub fn initial(logging_on: bool) -> Self {
        let mask = if logging_on {
            u32::MAX
        } else {
            Self::bits(&[Category::STATUS_ERROR, Category::STATUS_WARNING])
        };
        Self(AtomicU32::new(mask))
    }

    fn bits(categories: &[Category]) -> u32 {
        categories.iter().fold(0, |acc, c| acc | c.bit())
    }

    /// Applies `fmi2SetDebugLogging`, which controls debug logging (FMI 2.0, 2.1.5):
    /// `logging_on` with no categories enables all categories, `logging_on` with categories
    /// enables exactly those, and `!logging_on` disables all, except that the reason of an
    /// fmi2Error or fmi2Fatal (`logStatusError`) is always passed on: it is no debug
    /// message, and a failed call without one leaves the user guessing (as in the Modelica
    /// Association's Reference FMUs).
    pub fn set(&self, logging_on: bool, categories: &[Category]) {
        let mask = match (logging_on, categories.is_empty()) {
            (false, _) => 0,
            (true, true) => u32::MAX,
            (true, false) => Self::bits(categories),
        };
        self.0
            .store(mask | Category::STATUS_ERROR.bit(), Ordering::Relaxed);
    }

    /// Whether `category` is passed to the logger.
    #[inline]
    pub fn enabled(&self, category: Category) -> bool {
        self.0.load(Ordering::Relaxed) & category.bit() != 0
    }
}

/// One message for the logger.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Record {
    /// Status passed to the logger.
    pub status: fmi2Status,
    /// Category of the message.
    pub category: Category,
    /// The text.
    pub message: String,
}

impl Record {
    /// An error message (category `logStatusError`, status fmi2Error).
    pub fn error(message: String) -> Self {
        Self {
            status: fmi2Status_fmi2Error,
            category: Category::STATUS_ERROR,
            message,
        }
    }

    /// A fatal message (category `logStatusError`, status fmi2Fatal).
    pub fn fatal(message: String) -> Self {
        Self {
            status: fmi2Status_fmi2Fatal,
            category: Category::STATUS_ERROR,
            message,
        }
    }

    /// A discard notice (category `logStatusWarning`, status fmi2Discard).
    pub fn discard(message: String) -> Self {
        Self {
            status: fmi2Status_fmi2Discard,
            category: Category::STATUS_WARNING,
            message,
        }
    }

    /// An informational message of `category` with status fmi2OK.
    pub fn info(category: Category, message: String) -> Self {
        Self {
            status: fmi2Status_fmi2OK,
            category,
            message,
        }
    }
}

/// The importer's logger with the instance name and environment it is called with.
#[derive(Debug)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: Environment,
    categories: &'static [LogCategory],
    instance_name: CString,
    /// Categories passed on.
    pub mask: CategoryMask,
}

/// The importer's opaque `componentEnvironment`, only ever passed back to the logger.
#[derive(Debug)]
struct Environment(fmi2ComponentEnvironment);

// SAFETY: the pointer is never dereferenced by the FMU, only handed back to the importer's
// logger, which the standard requires to accept it from whichever thread calls the FMU.
unsafe impl Send for Environment {}
// SAFETY: as above; the FMU only copies the pointer value.
unsafe impl Sync for Environment {}

impl Logger {
    /// A logger calling `callback` (if any) with `environment` and `instance_name`, for a
    /// model with the extra log categories `categories`.
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: &CStr,
        logging_on: bool,
        categories: &'static [LogCategory],
    ) -> Self {
        Self {
            callback,
            environment: Environment(environment),
            categories,
            instance_name: instance_name.to_owned(),
            mask: CategoryMask::initial(logging_on),
        }
    }

    /// Passes `record` to the importer if its category is enabled.
    pub fn emit(&self, record: &Record) {
        if !self.mask.enabled(record.category) {
            return;
        }
        let Some(callback) = self.callback else {
            return;
        };
        let message = c_text(&record.message);
        let name = record
            .category
            .spec(self.categories)
            .map_or("logStatusError", |c| c.name);
        let category = c_text(name);
        // SAFETY: the callback is the importer's fmi2CallbackLogger; every string argument is
        // a valid NUL-terminated C string that lives until the call returns, and the format
        // "%s" consumes exactly the one string argument passed after it.
        unsafe {
            callback(
                self.environment.0,
                self.instance_name.as_ptr(),
                record.status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

/// `text` as a C string, with interior NUL bytes replaced so nothing is cut silently.
pub fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', "\\0")).unwrap_or_default()
}

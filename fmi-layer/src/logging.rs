//! Messages to the master's logger, FMI 2.0's or FMI 3.0's ([`Logger`]).
//! Text is formatted in Rust; FMI 2.0's variadic logger gets it as `"%s"`
//! plus the text, so a `%` in a message cannot crash the master.
//! Warnings, discards, errors and fatals always reach the logger; other
//! categories only when debug logging enables them.
//!
//! The status policy for warnings lives here ([`LogCtx::call_status`]): a
//! condition that does not stop the computation ([`Log::warning`]) is logged
//! with status Warning under `logStatusWarning`, and the call still
//! returns OK, because strict masters (OMSimulator, fmusim) abort a run
//! on any Warning returned from a step. Only a result that is really
//! degraded ([`Log::degraded`]) makes the call return Warning.

use crate::fmi2::types::fmi2CallbackFunctions;
use crate::fmi3::types::{fmi3InstanceEnvironment, fmi3LogMessageCallback};
use crate::model::Log;
use crate::status::Status;
use std::ffi::CString;

/// The master's logger, as the front that instantiated the FMU received it.
#[derive(Clone, Copy)]
pub enum Logger {
    Fmi2(fmi2CallbackFunctions),
    Fmi3 {
        log_message: fmi3LogMessageCallback,
        environment: fmi3InstanceEnvironment,
    },
}

/// The logger, the instance name and the enabled categories.
pub struct LogCtx {
    pub logger: Logger,
    pub instance_name: CString,
    /// Category names, in declaration order (standard ones first).
    pub categories: Vec<&'static str>,
    /// Which categories are on, same order as `categories`.
    enabled: Vec<bool>,
    /// Whether any category is on (checked on every call).
    any_on: bool,
    /// Set when the current call's result is degraded ([`Log::degraded`]).
    pub degraded: bool,
}

// SAFETY: the callbacks and the environment pointer belong to the master,
// which the standard makes responsible for calling an instance from one
// thread at a time; we never share them between instances.
unsafe impl Send for LogCtx {}

fn cstring(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{2400}")).unwrap_or_default()
}

impl LogCtx {
    /// A context with every category on or off.
    pub fn new(
        logger: Logger,
        instance_name: CString,
        categories: Vec<&'static str>,
        on: bool,
    ) -> LogCtx {
        LogCtx {
            logger,
            instance_name,
            enabled: vec![on; categories.len()],
            any_on: on && !categories.is_empty(),
            categories,
            degraded: false,
        }
    }

    /// Turns debug logging on or off for all categories.
    pub fn set_all(&mut self, on: bool) {
        self.enabled.iter_mut().for_each(|e| *e = on);
        self.any_on = on && !self.enabled.is_empty();
    }

    /// Turns category `i` (an [`LogCtx::index`]) on or off.
    pub fn set(&mut self, i: usize, on: bool) {
        if let Some(e) = self.enabled.get_mut(i) {
            *e = on;
        }
        self.any_on = self.enabled.iter().any(|&e| e);
    }

    /// Index of a category by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.categories.iter().position(|c| *c == name)
    }

    /// The usual case, debug logging off, is answered inline, without the
    /// name search.
    #[inline]
    fn category_on(&self, category: &str) -> bool {
        self.any_on && self.named_on(category)
    }

    fn named_on(&self, category: &str) -> bool {
        let all = self.index("logAll").is_some_and(|i| self.enabled[i]);
        all || self.index(category).is_some_and(|i| self.enabled[i])
    }

    /// Sends one message. Status ≥ warning is never filtered.
    pub fn send(&self, status: Status, category: &str, message: &str) {
        if status == Status::OK && !self.category_on(category) {
            return;
        }
        let cat = cstring(category);
        let msg = cstring(message);
        match self.logger {
            Logger::Fmi2(cb) => {
                let Some(logger) = cb.logger else {
                    return;
                };
                // SAFETY: the logger is the master's variadic callback; we pass
                // exactly one vararg, a NUL-terminated string, matching "%s".
                unsafe {
                    logger(
                        cb.componentEnvironment,
                        self.instance_name.as_ptr(),
                        status as libc::c_int,
                        cat.as_ptr(),
                        c"%s".as_ptr(),
                        msg.as_ptr(),
                    );
                }
            }
            Logger::Fmi3 {
                log_message: Some(log),
                environment,
            } => {
                // SAFETY: the master's fmi3LogMessageCallback, with its own
                // environment pointer and two NUL-terminated strings.
                unsafe {
                    log(
                        environment,
                        status as libc::c_int,
                        cat.as_ptr(),
                        msg.as_ptr(),
                    )
                }
            }
            Logger::Fmi3 { .. } => {}
        }
    }

    /// Whether every FMI call should be traced.
    #[inline]
    pub fn tracing(&self) -> bool {
        self.category_on("logAll")
    }

    /// The status a call returns, given what its body returned: Status::Warning
    /// at least if the result was degraded during the call; an informational
    /// warning does not change it.
    pub fn call_status(&self, status: Status) -> Status {
        if self.degraded {
            status.max(Status::Warning)
        } else {
            status
        }
    }

    /// The category for a status.
    pub fn status_category(status: Status) -> &'static str {
        match status {
            Status::OK | Status::Pending => "logEvents",
            Status::Warning => "logStatusWarning",
            Status::Discard => "logStatusDiscard",
            Status::Error => "logStatusError",
            Status::Fatal => "logStatusFatal",
        }
    }
}

impl Log for LogCtx {
    fn enabled(&self, category: &str) -> bool {
        self.category_on(category)
    }
    fn event(&mut self, category: &str, message: &str) {
        self.send(Status::OK, category, message);
    }
    fn warning(&mut self, message: &str) {
        self.send(Status::Warning, "logStatusWarning", message);
    }
    fn degraded(&mut self, message: &str) {
        self.degraded = true;
        self.send(Status::Warning, "logStatusWarning", message);
    }
}

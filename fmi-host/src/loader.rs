//! What the FMI 2.0 and FMI 3.0 sides of the master share: the macro that
//! turns a list of C functions into a struct resolved from a binary (or
//! taken from this process), the loaded binary ([`Loaded`]), and the log
//! messages an instance collects.

use crate::Messages;
use libc::{c_char, c_int};
use std::ffi::CStr;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A struct of a binary's C functions, resolved by their names.
pub trait Functions: Copy + Sized {
    /// # Safety
    /// `lib` must export the struct's symbols with the signatures of its
    /// fields.
    unsafe fn resolve(lib: &libloading::Library) -> Result<Self, String>;
}

/// A struct `$fns` with one field per C function (named as the symbol),
/// its [`Functions`] impl, and the exported macro `$in_process!`, which
/// builds it from the functions that `export_fmu!` defines in the module
/// `$module` of the calling crate's root.
macro_rules! fmi_functions {
    (
        $(#[$meta:meta])*
        struct $fns:ident, $in_process:ident, $module:ident, $($path:ident)::+;
        $($name:ident : $ty:ty;)*
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy)]
        pub struct $fns { $(pub $name: $ty,)* }

        impl $crate::loader::Functions for $fns {
            unsafe fn resolve(lib: &libloading::Library) -> Result<$fns, String> {
                Ok($fns { $($name:
                    // SAFETY: per this function's contract the symbol has type `$ty`.
                    *unsafe { lib.get::<$ty>(concat!(stringify!($name), "\0").as_bytes()) }
                        .map_err(|e| format!("{}: {e}", stringify!($name)))?
                ,)* })
            }
        }

        #[doc = concat!(
            "The functions of the `export_fmu!` invocation in the calling crate (module `",
            stringify!($module),
            "` of its root), as [`",
            stringify!($fns),
            "`]: the fuzz targets call the real C ABI in-process, without dlopen."
        )]
        // `crate::` on purpose: the module is in the calling crate.
        #[allow(clippy::crate_in_macro_def)]
        #[macro_export]
        macro_rules! $in_process {
            () => {{
                #[allow(clippy::missing_transmute_annotations)]
                let fns = $crate::$($path)::+ { $($name:
                    // SAFETY: `export_fmu!` defines each of these functions
                    // with the signature the field's type spells (status
                    // enums as C ints, FMI 3.0's bool as a byte).
                    unsafe { ::std::mem::transmute(crate::$module::$name as *const ()) }
                ,)* };
                fns
            }};
        }
    };
}
pub(crate) use fmi_functions;

/// A loaded FMU binary, or the functions linked into this process: the
/// FMI 2.0 [`crate::Library`] and the FMI 3.0 [`crate::fmi3::Library3`].
pub struct Loaded<F> {
    _lib: Option<libloading::Library>,
    pub fns: F,
    pub path: PathBuf,
}

impl<F: Functions> Loaded<F> {
    /// Loads a binary and resolves its functions.
    pub fn load(path: &Path) -> Result<Arc<Self>, String> {
        // SAFETY: loading runs the library's initialisers; ours have none.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("{}: {e}", path.display()))?;
        // SAFETY: a binary of this project, which exports FMI 2.0 and FMI 3.0.
        let fns = unsafe { F::resolve(&lib)? };
        Ok(Arc::new(Loaded {
            _lib: Some(lib),
            fns,
            path: path.to_path_buf(),
        }))
    }

    /// The functions linked into this process ([`crate::in_process_fns!`],
    /// [`crate::in_process_fns3!`]), named `name` in messages.
    pub fn in_process(fns: F, name: &str) -> Arc<Self> {
        Arc::new(Loaded {
            _lib: None,
            fns,
            path: PathBuf::from(name),
        })
    }
}

/// Appends (status, category, text) to the [`Messages`] that `env` points
/// to: the body of both versions' loggers.
///
/// # Safety
/// `env` must be NULL or point to a live [`Messages`]; the strings NULL or
/// NUL-terminated.
pub(crate) unsafe fn push_message(
    env: *mut libc::c_void,
    status: c_int,
    category: *const c_char,
    text: *const c_char,
) {
    let s = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: per the contract, env is NULL or a live &Messages.
    if let Some(Ok(mut m)) = unsafe { (env as *const Messages).as_ref() }.map(|m| m.lock()) {
        m.push((status, s(category), s(text)));
    }
}

/// The text of the last message, or "".
pub(crate) fn last_message(messages: &Messages) -> String {
    messages
        .lock()
        .ok()
        .and_then(|m| m.last().map(|x| x.2.clone()))
        .unwrap_or_default()
}

/// Ok for OK and Warning (the same codes in both versions), else Err with
/// the status and the last message.
pub(crate) fn check(status: c_int, messages: &Messages) -> Result<(), String> {
    if status <= 1 {
        Ok(())
    } else {
        Err(format!("status {status}: {}", last_message(messages)))
    }
}

/// Why an instantiation returned NULL: `function` and every message.
pub(crate) fn null_instance(function: &str, messages: &Messages) -> String {
    let text = messages
        .lock()
        .map(|m| format!("{m:?}"))
        .unwrap_or_default();
    format!("{function} returned NULL: {text}")
}

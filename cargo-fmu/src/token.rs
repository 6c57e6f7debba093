//! Whether the binary for this machine answers to the XML's identity: it
//! instantiates with the XML's `guid` (FMI 2.0) or `instantiationToken`
//! (FMI 3.0), and refuses a changed one (the check that stops a master
//! from driving a binary with another model's description).

use crate::schema::Description;
use std::ffi::{CString, c_char, c_int, c_void};
use std::path::PathBuf;
use std::ptr::{null, null_mut};

type Fmi2Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const Fmi2Callbacks,
    c_int,
    c_int,
) -> *mut c_void;
type FreeInstance = unsafe extern "C" fn(*mut c_void);
type Fmi3InstantiateMe = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    *mut c_void,
    Option<Fmi3Log>,
) -> *mut c_void;
type Fmi3InstantiateCs = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    bool,
    bool,
    *const u32,
    usize,
    *mut c_void,
    Option<Fmi3Log>,
    Option<unsafe extern "C" fn()>,
) -> *mut c_void;
type Fmi3Log = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);
// The logger is variadic in C; a master that does not format the message
// may read it through the fixed arguments, as here.
type Fmi2Log =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

#[repr(C)]
struct Fmi2Callbacks {
    logger: Option<Fmi2Log>,
    allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    env: *mut c_void,
}

unsafe extern "C" fn log2(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
) {
}
unsafe extern "C" fn log3(_: *mut c_void, _: c_int, _: *const c_char, _: *const c_char) {}
unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc takes any sizes and returns NULL or a block.
    unsafe { libc::calloc(n, size) }
}
unsafe extern "C" fn free(p: *mut c_void) {
    // SAFETY: p came from calloc above (or is NULL).
    unsafe { libc::free(p) }
}

/// A changed token: its last character replaced.
fn changed(token: &str) -> String {
    let mut t: Vec<char> = token.chars().collect();
    match t.last_mut() {
        Some(c) => *c = if *c == '0' { '1' } else { '0' },
        None => t.push('x'),
    }
    t.into_iter().collect()
}

struct TempFile(PathBuf);
impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Whether instantiating with `token` gives an instance (freed again).
fn instantiates(lib: &libloading::Library, md: &Description, token: &str) -> Result<bool, String> {
    let name = CString::new("cargo-fmu-check").map_err(|e| e.to_string())?;
    let token = CString::new(token).map_err(|_| "the token holds a NUL byte".to_string())?;
    let resources = CString::new("file:///nonexistent/resources/").map_err(|e| e.to_string())?;
    let symbol = |s: &str| format!("a symbol {s} is missing: {s}");
    // SAFETY (for each call below): the symbols have the signatures of the
    // FMI headers, the strings live across the calls, and a non-NULL
    // instance is freed once with the version's FreeInstance.
    if md.version == 2 {
        // fmi2CoSimulation = 1, fmi2ModelExchange = 0.
        let kind = i32::from(md.has("CoSimulation"));
        // SAFETY: see above.
        let inst: libloading::Symbol<Fmi2Instantiate> =
            unsafe { lib.get(b"fmi2Instantiate") }.map_err(|_| symbol("fmi2Instantiate"))?;
        // SAFETY: see above.
        let free_instance: libloading::Symbol<FreeInstance> =
            unsafe { lib.get(b"fmi2FreeInstance") }.map_err(|_| symbol("fmi2FreeInstance"))?;
        let cb = Fmi2Callbacks {
            logger: Some(log2),
            allocate: Some(allocate),
            free: Some(free),
            step_finished: None,
            env: std::ptr::null_mut(),
        };
        // SAFETY: see above.
        let c = unsafe {
            inst(
                name.as_ptr(),
                kind,
                token.as_ptr(),
                resources.as_ptr(),
                &cb,
                0,
                0,
            )
        };
        if !c.is_null() {
            // SAFETY: see above.
            unsafe { free_instance(c) };
        }
        return Ok(!c.is_null());
    }
    // SAFETY: see above.
    let free_instance: libloading::Symbol<FreeInstance> =
        unsafe { lib.get(b"fmi3FreeInstance") }.map_err(|_| symbol("fmi3FreeInstance"))?;
    let (n, t, r) = (name.as_ptr(), token.as_ptr(), resources.as_ptr());
    let c = if md.has("ModelExchange") {
        // SAFETY: see above.
        let inst: libloading::Symbol<Fmi3InstantiateMe> =
            unsafe { lib.get(b"fmi3InstantiateModelExchange") }
                .map_err(|_| symbol("fmi3InstantiateModelExchange"))?;
        // SAFETY: see above.
        unsafe { inst(n, t, r, false, false, null_mut(), Some(log3)) }
    } else {
        // SAFETY: see above.
        let inst: libloading::Symbol<Fmi3InstantiateCs> =
            unsafe { lib.get(b"fmi3InstantiateCoSimulation") }
                .map_err(|_| symbol("fmi3InstantiateCoSimulation"))?;
        // SAFETY: see above.
        unsafe {
            inst(
                n,
                t,
                r,
                false,
                false,
                false,
                false,
                null(),
                0,
                null_mut(),
                Some(log3),
                None,
            )
        }
    };
    if !c.is_null() {
        // SAFETY: see above.
        unsafe { free_instance(c) };
    }
    Ok(!c.is_null())
}

/// The token's faults for the binary `bytes`.
pub fn faults(bytes: &[u8], md: &Description) -> Vec<String> {
    static COUNT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = std::env::temp_dir().join(format!(
        "cargo-fmu-check-{}-{n}{}",
        std::process::id(),
        std::env::consts::DLL_SUFFIX
    ));
    if let Err(e) = std::fs::write(&path, bytes) {
        return vec![format!(
            "cannot write it to {} to load it: {e}",
            path.display()
        )];
    }
    let _cleanup = TempFile(path.clone());
    // SAFETY: loading runs the library's initialisers; the checker's help
    // says to check only FMUs one trusts.
    let lib = match unsafe { libloading::Library::new(&path) } {
        Ok(l) => l,
        Err(e) => return vec![format!("does not load on this machine: {e}")],
    };
    let what = if md.version == 2 {
        "guid"
    } else {
        "instantiationToken"
    };
    let mut out = Vec::new();
    match instantiates(&lib, md, &md.token) {
        Ok(true) => {}
        Ok(false) => out.push(format!(
            "refuses the XML's {what} {}: the binary is not this model description's",
            md.token
        )),
        Err(e) => out.push(e),
    }
    match instantiates(&lib, md, &changed(&md.token)) {
        Ok(false) | Err(_) => {}
        Ok(true) => out.push(format!(
            "accepts a {what} other than the XML's: it does not check it"
        )),
    }
    out
}

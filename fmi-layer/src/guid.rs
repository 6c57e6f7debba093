//! The GUID: a deterministic hash of the model's identity and variable table,
//! so the XML and the binary agree and two different FMUs never share one.

use std::any::TypeId;
use std::sync::Mutex;

use crate::model::Model;
use crate::table::{Kind, ModelInfo};

/// What instantiation needs of a model's table, computed once per process:
/// its GUID, and the result of the table's consistency check.
pub(crate) struct Identity {
    pub guid: &'static str,
    pub check: Result<(), String>,
}

/// The [`Identity`] of `M`. The first instantiation of each model type
/// hashes and checks its table; later ones (a master creating thousands of
/// instances) only look it up.
pub(crate) fn identity<M: Model>() -> &'static Identity {
    static CACHE: Mutex<Vec<(TypeId, &'static Identity)>> = Mutex::new(Vec::new());
    let id = TypeId::of::<M>();
    // A panic elsewhere cannot leave the list half-written: push is its only write.
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(&(_, found)) = cache.iter().find(|(t, _)| *t == id) {
        return found;
    }
    let info = M::info();
    let made: &'static Identity = Box::leak(Box::new(Identity {
        guid: Box::leak(guid(info).into_boxed_str()),
        check: info.check(),
    }));
    cache.push((id, made));
    made
}

/// 64-bit FNV-1a, continued from `h`.
pub fn fnv1a(mut h: u64, data: &[u8]) -> u64 {
    for &b in data {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The FNV-1a 64 offset basis.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// The GUID of a model, as `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`.
pub fn guid<M>(info: &ModelInfo<M>) -> String {
    let mut text = String::new();
    text.push_str(info.model_identifier);
    text.push('\u{1f}');
    text.push_str(info.model_name);
    text.push('\u{1f}');
    text.push_str(info.version);
    for (vr, v) in info.indexed() {
        text.push('\u{1e}');
        text.push_str(&format!(
            "{}|{}|{}|{:?}|{:?}|{:?}|{:?}",
            v.name,
            vr,
            v.base_type().name(),
            v.causality,
            v.variability,
            v.initial,
            v.start_text()
        ));
        if let Some(x) = v.derivative_of {
            text.push_str(&format!("|der {x}"));
        }
        if let Some(r) = v.kind.real_attrs() {
            let f = format!("|{}|{:?}|{:?}|{:?}", r.unit, r.min, r.max, r.nominal);
            text.push_str(&f);
        }
        match &v.kind {
            Kind::Integer { min, max, .. } => text.push_str(&format!("|{min:?}|{max:?}")),
            Kind::Enumeration { ty, .. } => {
                text.push_str(ty.name);
                for (item, _) in ty.items {
                    text.push('|');
                    text.push_str(item);
                }
            }
            Kind::Real { .. } | Kind::Boolean { .. } => {}
        }
    }
    let a = fnv1a(FNV_OFFSET, text.as_bytes());
    let b = fnv1a(a ^ 0x9e37_79b9_7f4a_7c15, text.as_bytes());
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_known_values() {
        // Reference values of the FNV-1a 64 specification.
        assert_eq!(fnv1a(FNV_OFFSET, b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a(FNV_OFFSET, b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a(FNV_OFFSET, b"foobar"), 0x85944171f73967e8);
    }
}

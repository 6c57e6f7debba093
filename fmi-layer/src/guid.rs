//! The GUID: a deterministic hash of the model's identity and variable table,
//! so the XML and the binary agree and two different FMUs never share one.

use std::any::TypeId;
use std::sync::Mutex;

use crate::model::Model;
use crate::table::{Kind, ModelInfo, StateVrs};

/// The length of a GUID as [`guid`] writes it: `{8-4-4-4-12}`.
const GUID_LEN: usize = 38;

/// A GUID as [`guid`] writes it, held by value: an instance keeps one
/// without a heap allocation, and a process-wide cache of them owns no
/// memory that an unloaded library would leave behind.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Guid([u8; GUID_LEN]);

impl Guid {
    fn of(text: &str) -> Guid {
        let mut b = [0; GUID_LEN];
        b.copy_from_slice(text.as_bytes());
        Guid(b)
    }

    /// The GUID as text.
    pub fn as_str(&self) -> &str {
        std::str::from_utf8(&self.0).unwrap_or_default()
    }
}

impl std::fmt::Display for Guid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What instantiation needs of a model's table: its GUID, and whether the
/// table passes its consistency check.
#[derive(Clone, Copy)]
pub(crate) struct Identity {
    pub guid: Guid,
    pub table_ok: bool,
    pub states: StateVrs,
}

/// The [`Identity`] of `M`, computed at the first instantiation of each
/// model type in a process and looked up after it (a master creating
/// thousands of instances). The cache is a fixed array in a static, so it
/// allocates nothing; a process with more model types than it has slots
/// computes the rest each time.
pub(crate) fn identity<M: Model>() -> Identity {
    static CACHE: Mutex<[Option<(TypeId, Identity)>; 8]> = Mutex::new([None; 8]);
    let ty = TypeId::of::<M>();
    // Every write is one whole slot, so a poisoned lock holds no torn entry.
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, found)) = cache.iter().flatten().find(|(t, _)| *t == ty) {
        return *found;
    }
    let info = M::info();
    let made = Identity {
        guid: Guid::of(&guid(info)),
        table_ok: info.check().is_ok(),
        states: info.state_set(),
    };
    if let Some(slot) = cache.iter_mut().find(|s| s.is_none()) {
        *slot = Some((ty, made));
    }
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

/// The GUID of a model, as `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`: FMI 2.0's
/// `guid` and FMI 3.0's `instantiationToken`, which the master passes back at
/// instantiation and the binary compares with its own.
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
            // A display unit other than the unit's default (so the GUIDs of
            // tables that keep the defaults are what they were).
            if r.display_unit != crate::units::display_unit(r.unit) {
                text.push_str(&format!("|display {:?}", r.display_unit));
            }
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
    fn a_guid_has_the_length_the_cache_holds() {
        let text = format!(
            "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
            u64::MAX >> 32,
            0xffff,
            0xffff,
            0xffff,
            0xffff_ffff_ffffu64
        );
        assert_eq!(text.len(), GUID_LEN);
        assert_eq!(Guid::of(&text).as_str(), text);
    }

    #[test]
    fn fnv_known_values() {
        // Reference values of the FNV-1a 64 specification.
        assert_eq!(fnv1a(FNV_OFFSET, b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a(FNV_OFFSET, b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a(FNV_OFFSET, b"foobar"), 0x85944171f73967e8);
    }
}

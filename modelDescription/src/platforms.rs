//! The platforms the FMUs ship binaries for, and where each version of the
//! standard puts their binary in the archive.
//!
//! FMI 2.0 names a platform by its system and word size only (`linux64`,
//! `win64`), so an x86-64 and an aarch64 Linux binary cannot share one FMI 2.0
//! archive: the aarch64 one goes, as `binaries/linux64/`, into an archive of
//! its own under `aarch64-linux/` (where fmpy and OpenModelica, which read
//! `linux64` on aarch64 too, load it). FMI 3.0 names the architecture
//! (`aarch64-linux`), so its one archive per model holds every platform.

/// One platform: a Rust target and its names in the archives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Platform {
    /// The Rust target triple the binary is built for.
    pub triple: &'static str,
    /// The binary's file name: `<prefix><cargo name><extension>` of the cdylib.
    pub prefix: &'static str,
    pub extension: &'static str,
    /// FMI 2.0's folder below `binaries/`.
    pub fmi2: &'static str,
    /// The FMI 2.0 archive's folder below the dist folder ("" for dist itself).
    pub fmi2_dir: &'static str,
    /// FMI 3.0's platform tuple, its folder below `binaries/`.
    pub fmi3: &'static str,
}

/// Linux x86-64: always built (build-fmu.sh, the host's target).
pub const X86_64_LINUX: Platform = Platform {
    triple: "x86_64-unknown-linux-gnu",
    prefix: "lib",
    extension: ".so",
    fmi2: "linux64",
    fmi2_dir: "",
    fmi3: "x86_64-linux",
};

/// Every platform, the host's first; the others are built by scripts/cross.sh.
pub const ALL: [Platform; 3] = [
    X86_64_LINUX,
    Platform {
        triple: "aarch64-unknown-linux-gnu",
        prefix: "lib",
        extension: ".so",
        fmi2: "linux64",
        fmi2_dir: "aarch64-linux",
        fmi3: "aarch64-linux",
    },
    Platform {
        triple: "x86_64-pc-windows-gnu",
        prefix: "",
        extension: ".dll",
        fmi2: "win64",
        fmi2_dir: "",
        fmi3: "x86_64-windows",
    },
];

impl Platform {
    /// The platform of a target triple.
    pub fn of(triple: &str) -> Option<&'static Platform> {
        ALL.iter().find(|p| p.triple == triple)
    }

    /// The file cargo writes for the cdylib whose Linux file is `cargo_lib`
    /// (`lib<name>.so`, as `fmu-pack list` prints it).
    pub fn cargo_file(&self, cargo_lib: &str) -> String {
        let name = cargo_lib.trim_start_matches("lib").trim_end_matches(".so");
        format!("{}{name}{}", self.prefix, self.extension)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_archive_folder_holds_at_most_one_binary_per_platform_name() {
        for (i, a) in ALL.iter().enumerate() {
            for b in &ALL[i + 1..] {
                assert_ne!(a.fmi3, b.fmi3);
                assert!(a.fmi2_dir != b.fmi2_dir || a.fmi2 != b.fmi2, "{a:?} {b:?}");
            }
        }
    }

    #[test]
    fn windows_has_no_lib_prefix() {
        let w = Platform::of("x86_64-pc-windows-gnu").unwrap();
        assert_eq!(w.cargo_file("libhydraulic_servo.so"), "hydraulic_servo.dll");
        assert_eq!(
            X86_64_LINUX.cargo_file("libdahlquist.so"),
            "libdahlquist.so"
        );
    }
}

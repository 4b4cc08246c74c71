//! A run's id: a stable hash of what determines its result.
//!
//! SHA-256 (the `sha2` crate) of the run folder's `scenario.resolved.toml`
//! (every key with its value, the URDF and the meshes named by the folder's
//! own copies, so no path of this machine enters) followed by the bytes of
//! every file the run reads: the URDF text, then each mesh file's bytes in
//! `[[surface]]` order. SHA-256 is specified by FIPS 180-4, so the id is the
//! same on every platform and in every release of the crate, unlike `std`'s
//! `DefaultHasher`, whose output is not specified. The arm is built from the
//! URDF alone (its collision shapes are primitives), so the URDF text and the
//! mesh bytes are the whole input: editing the base, the URDF or a mesh file
//! changes the id, and a stale result is never reused. A scenario without a
//! mesh hashes exactly what it did before meshes were hashed.

use sha2::{Digest, Sha256};

use crate::scenario::Scenario;

/// Hex digits of the id: 64 bits, so that two runs of a million-run sweep
/// collide with probability about 10^12 / 2^65 ~ 3e-8.
pub const RUN_ID_HEX_DIGITS: usize = 16;

/// The id of a run of `scenario` (16 lowercase hex digits).
pub fn run_id(scenario: &Scenario) -> String {
    let mut hasher = Sha256::new();
    hasher.update(scenario.run_folder_toml().as_bytes());
    hasher.update([0u8]);
    hasher.update(scenario.urdf_text.as_bytes());
    for mesh in &scenario.meshes {
        // Length-prefixed, so that no two lists of files hash alike.
        hasher.update([0u8]);
        hasher.update((mesh.bytes.len() as u64).to_le_bytes());
        hasher.update(mesh.bytes.as_slice());
    }
    let digest = hasher.finalize();
    digest
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect::<String>()[..RUN_ID_HEX_DIGITS]
        .to_string()
}

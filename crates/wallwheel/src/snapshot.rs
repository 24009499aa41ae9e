//! Snapshots as bytes: a versioned, checksummed little-endian image of a [`VehicleState`].
//!
//! Layout: the magic `b"WWS"`, one byte of format version ([`VERSION`]), then every number of
//! the state in [`VehicleState::visit`] order as f64 bit patterns, then an FNV-1a 64 checksum of
//! everything before it. A truncated, extended or corrupted buffer is an error, never a panic;
//! so is a snapshot of another format version, which is refused rather than misread.

use crate::vehicle::{hash_bytes, VehicleState, HASH_SEED};

const MAGIC: &[u8; 3] = b"WWS";
/// The snapshot format this build writes and reads: the ASCII digit after the magic. Bumped
/// whenever [`VehicleState`] changes what it holds.
pub const VERSION: u8 = b'2';

/// Why bytes could not be read back as a snapshot.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SnapshotError {
    /// The buffer does not start with the snapshot magic `WWS`.
    BadMagic,
    /// A snapshot of format version `found` (an ASCII byte); this build reads [`VERSION`].
    Version { found: u8 },
    /// The buffer has `got` bytes where a snapshot has `expected`.
    BadLength { got: usize, expected: usize },
    /// The checksum does not match: the bytes were changed.
    BadChecksum,
    /// A number that a state cannot hold (NaN, or a mass or inertia ≤ 0).
    BadValue,
}

impl core::fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SnapshotError::BadMagic => write!(f, "not a wallwheel snapshot (bad magic)"),
            SnapshotError::Version { found } => write!(
                f,
                "snapshot format version {}: this build reads version {}",
                char::from(*found).escape_default(),
                char::from(VERSION)
            ),
            SnapshotError::BadLength { got, expected } => {
                write!(f, "snapshot is {got} bytes, expected {expected}")
            }
            SnapshotError::BadChecksum => write!(f, "snapshot checksum mismatch (corrupted)"),
            SnapshotError::BadValue => write!(f, "snapshot holds an invalid number"),
        }
    }
}
impl std::error::Error for SnapshotError {}

fn fnv(bytes: &[u8]) -> u64 {
    let mut h = HASH_SEED;
    hash_bytes(&mut h, bytes);
    h
}

/// A state to read bytes into (every number is overwritten).
fn blank() -> VehicleState {
    VehicleState {
        body: crate::body::RigidBody::new(1.0, crate::math::Vec3::new(1.0, 1.0, 1.0)),
        steer: 0.0,
        time: 0.0,
        wheels: Default::default(),
        drivetrain: Default::default(),
    }
}

/// How many numbers a state holds.
fn count() -> usize {
    let mut n = 0;
    blank().visit(&mut |_| n += 1);
    n
}

impl VehicleState {
    /// The snapshot as bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        out.push(VERSION);
        let mut s = *self;
        s.visit(&mut |v| out.extend_from_slice(&v.to_bits().to_le_bytes()));
        let sum = fnv(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// Read a snapshot written by [`VehicleState::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<VehicleState, SnapshotError> {
        let expected = 4 + 8 * count() + 8;
        if bytes.len() < 4 || &bytes[..3] != MAGIC {
            return Err(SnapshotError::BadMagic);
        }
        if bytes[3] != VERSION {
            return Err(SnapshotError::Version { found: bytes[3] });
        }
        if bytes.len() != expected {
            return Err(SnapshotError::BadLength {
                got: bytes.len(),
                expected,
            });
        }
        let (body, sum) = bytes.split_at(expected - 8);
        if fnv(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
            return Err(SnapshotError::BadChecksum);
        }
        let mut s = blank();
        let mut k = 4;
        let mut ok = true;
        s.visit(&mut |v| {
            *v = f64::from_bits(u64::from_le_bytes(
                bytes[k..k + 8].try_into().expect("8 bytes"),
            ));
            ok &= v.is_finite();
            k += 8;
        });
        let b = &s.body;
        let positive =
            b.mass > 0.0 && b.inertia_vs.x > 0.0 && b.inertia_vs.y > 0.0 && b.inertia_vs.z > 0.0;
        let d = &s.drivetrain;
        let whole = |x: f64, lo: f64, hi: f64| x.fract() == 0.0 && (lo..=hi).contains(&x);
        let drivetrain = d.engine_speed >= 0.0
            && whole(d.gear, -1.0, 12.0)
            && d.shift_timer >= 0.0
            && whole(d.buttons, 0.0, 3.0)
            && (0.0..=1.0).contains(&d.tcs_factor);
        if !(ok && positive && drivetrain) {
            return Err(SnapshotError::BadValue);
        }
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A snapshot of another format version is refused with its version named, never read as
    /// numbers of this one.
    #[test]
    fn snapshot_of_another_version_is_refused() {
        let mut bytes = blank().to_bytes();
        assert!(VehicleState::from_bytes(&bytes).is_ok());
        bytes[3] = VERSION + 1;
        let e = VehicleState::from_bytes(&bytes).unwrap_err();
        assert_eq!(e, SnapshotError::Version { found: VERSION + 1 });
        assert!(e.to_string().contains("this build reads version"), "{e}");
    }
}

//! Snapshots as bytes: a versioned, checksummed little-endian image of a [`VehicleState`].
//!
//! Layout: the magic `b"WWS"`, one byte of format version ([`VERSION`]), then every number of
//! the state in [`VehicleState::visit`] order as f64 bit patterns, then an FNV-1a 64 checksum of
//! everything before it. A truncated, extended or corrupted buffer is an error, never a panic;
//! so is a snapshot of another format version, which is refused rather than misread.
//!
//! Version `b'3'` added the drivetrain block's bounds ([`VehicleState::block_bounds`]) after the
//! numbers of version `b'2'`; a version-2 snapshot is still read, its bounds all free (it then
//! steps as its run did up to rounding, since the block is solved exactly from any start).

use crate::vehicle::{hash_bytes, VehicleState, HASH_SEED};

const MAGIC: &[u8; 3] = b"WWS";
/// The snapshot format this build writes and reads: the ASCII digit after the magic. Bumped
/// whenever [`VehicleState`] changes what it holds.
pub const VERSION: u8 = b'3';
/// The previous format, still read: version 3 without the block's bounds.
pub const VERSION_2: u8 = b'2';

/// Why bytes could not be read back as a snapshot.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SnapshotError {
    /// The buffer does not start with the snapshot magic `WWS`.
    BadMagic,
    /// A snapshot of format version `found` (an ASCII byte); this build reads [`VERSION`] (and
    /// [`VERSION_2`]).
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
                "snapshot format version {}: this build reads versions {} and {}",
                char::from(*found).escape_default(),
                char::from(VERSION),
                char::from(VERSION_2)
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
        block_bounds: Default::default(),
    }
}

/// How many numbers a snapshot of format `version` holds ([`VERSION`] or [`VERSION_2`]).
fn count(version: u8) -> usize {
    let mut n = 0;
    blank().visit(&mut |_| n += 1);
    if version == VERSION_2 {
        n - crate::solver::BLOCK_ROWS
    } else {
        n
    }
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
        if bytes.len() < 4 || &bytes[..3] != MAGIC {
            return Err(SnapshotError::BadMagic);
        }
        let version = bytes[3];
        if version != VERSION && version != VERSION_2 {
            return Err(SnapshotError::Version { found: version });
        }
        let numbers = count(version);
        let expected = 4 + 8 * numbers + 8;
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
        // Version 2 ends before the block's bounds, which the blank state has free.
        let mut s = blank();
        let mut k = 4;
        let mut ok = true;
        s.visit(&mut |v| {
            if k < expected - 8 {
                *v = f64::from_bits(u64::from_le_bytes(
                    bytes[k..k + 8].try_into().expect("8 bytes"),
                ));
                ok &= v.is_finite();
                k += 8;
            }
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
        let bounds = s
            .block_bounds
            .iter()
            .all(|b| crate::vehicle::is_bound_number(*b));
        if !(ok && positive && drivetrain && bounds) {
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
        for other in [VERSION + 1, b'1', b'0'] {
            bytes[3] = other;
            let e = VehicleState::from_bytes(&bytes).unwrap_err();
            assert_eq!(e, SnapshotError::Version { found: other });
            assert!(
                e.to_string().contains("this build reads versions 3 and 2"),
                "{e}"
            );
        }
    }

    /// A state with every number distinct and the block's bounds held.
    fn busy() -> VehicleState {
        let mut s = blank();
        let mut x = 0.0;
        s.visit(&mut |v| {
            x += 1.0;
            *v = x;
        });
        s.drivetrain = Default::default();
        s.block_bounds = [
            1.0, -1.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0,
        ];
        s
    }

    /// The same state in version 2's layout: every number but the block's bounds.
    fn version_2(s: &VehicleState) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        out.push(VERSION_2);
        let mut s = *s;
        let mut left = count(VERSION_2);
        s.visit(&mut |v| {
            if left > 0 {
                out.extend_from_slice(&v.to_bits().to_le_bytes());
                left -= 1;
            }
        });
        let sum = fnv(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// Version 3 round-trips every number, the block's bounds included; version 2 (13 numbers
    /// shorter) still reads, the same state with the bounds free; its length and checksum are
    /// checked as version 3's are.
    #[test]
    fn version_3_carries_the_bounds_and_version_2_still_reads() {
        let s = busy();
        let v3 = s.to_bytes();
        assert_eq!(v3[3], b'3');
        assert_eq!(VehicleState::from_bytes(&v3), Ok(s));
        let v2 = version_2(&s);
        assert_eq!(v3.len() - v2.len(), 8 * 13);
        let read = VehicleState::from_bytes(&v2).unwrap();
        assert_eq!(read.block_bounds, [0.0; 13]);
        assert_eq!(
            read,
            VehicleState {
                block_bounds: [0.0; 13],
                ..s
            }
        );
        // A version-2 header on version-3 numbers (and the reverse) is the wrong length.
        let mut relabelled = v3.clone();
        relabelled[3] = VERSION_2;
        assert!(matches!(
            VehicleState::from_bytes(&relabelled),
            Err(SnapshotError::BadLength { .. })
        ));
        let mut relabelled = v2.clone();
        relabelled[3] = VERSION;
        assert!(matches!(
            VehicleState::from_bytes(&relabelled),
            Err(SnapshotError::BadLength { .. })
        ));
        let mut corrupt = v2.clone();
        corrupt[20] ^= 1;
        assert_eq!(
            VehicleState::from_bytes(&corrupt),
            Err(SnapshotError::BadChecksum)
        );
    }

    /// A bound that is not −1, 0 or 1 is an invalid number, not read as free.
    #[test]
    fn a_bound_other_than_lower_free_or_upper_is_refused() {
        let mut s = busy();
        s.block_bounds[9] = 2.0;
        assert_eq!(
            VehicleState::from_bytes(&s.to_bytes()),
            Err(SnapshotError::BadValue)
        );
    }
}

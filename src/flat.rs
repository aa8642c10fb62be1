//! Large arrays of plain numbers serialised as one block each instead of number by number:
//! fixed-size values of floats as little-endian bytes (`#[serde(with = "crate::flat")]` on a
//! `Vec` field), unsigned integers as variable-length numbers (`crate::flat::compact`).
//!
//! The prepared-scene file holds Grand Central's 1.46 M triangles and 287,000 light-tree
//! nodes, and every tile of a render farm decodes them again. Through serde one number at a
//! time its 30 MB of geometry took 0.06 s and its 17.6 MB of trees 0.04 s to decode; as
//! blocks, read in a tight loop, 0.024 to 0.04 s and 0.02 s, in a file 2% larger
//! (docs/benchmarks.md, "The prepared file's arrays as blocks"). The bytes are
//! little-endian whatever the machine, as the rest of the file is.

use glam::{Vec2, Vec3};
use serde::de::{Deserializer, Visitor};
use serde::ser::Serializer;

/// A value of a fixed number of bytes, written and read as little-endian numbers.
pub trait Flat: Sized {
    /// Its size in the block, bytes.
    const BYTES: usize;
    /// Appends its bytes to `out`.
    fn put(&self, out: &mut Vec<u8>);
    /// Reads it back from exactly [`Flat::BYTES`] bytes.
    fn take(bytes: &[u8]) -> Self;
}

/// The `i`-th little-endian four-byte word of `bytes`.
pub fn word(bytes: &[u8], i: usize) -> [u8; 4] {
    bytes[4 * i..4 * i + 4]
        .try_into()
        .expect("four bytes of a word")
}

impl Flat for u32 {
    const BYTES: usize = 4;
    fn put(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn take(bytes: &[u8]) -> u32 {
        u32::from_le_bytes(word(bytes, 0))
    }
}

impl Flat for f32 {
    const BYTES: usize = 4;
    fn put(&self, out: &mut Vec<u8>) {
        // The bits, so that every float (NaN payloads included) reads back the same.
        self.to_bits().put(out);
    }
    fn take(bytes: &[u8]) -> f32 {
        f32::from_bits(u32::take(bytes))
    }
}

impl<const N: usize> Flat for [u32; N] {
    const BYTES: usize = 4 * N;
    fn put(&self, out: &mut Vec<u8>) {
        self.iter().for_each(|v| v.put(out));
    }
    fn take(bytes: &[u8]) -> [u32; N] {
        std::array::from_fn(|i| u32::from_le_bytes(word(bytes, i)))
    }
}

impl<const N: usize> Flat for [f32; N] {
    const BYTES: usize = 4 * N;
    fn put(&self, out: &mut Vec<u8>) {
        self.iter().for_each(|v| v.put(out));
    }
    fn take(bytes: &[u8]) -> [f32; N] {
        std::array::from_fn(|i| f32::from_bits(u32::from_le_bytes(word(bytes, i))))
    }
}

impl Flat for Vec2 {
    const BYTES: usize = 8;
    fn put(&self, out: &mut Vec<u8>) {
        self.to_array().put(out);
    }
    fn take(bytes: &[u8]) -> Vec2 {
        Vec2::from_array(Flat::take(bytes))
    }
}

impl Flat for Vec3 {
    const BYTES: usize = 12;
    fn put(&self, out: &mut Vec<u8>) {
        self.to_array().put(out);
    }
    fn take(bytes: &[u8]) -> Vec3 {
        Vec3::from_array(Flat::take(bytes))
    }
}

/// Serialises `values` as one block of bytes.
pub fn serialize<T: Flat, S: Serializer>(values: &[T], serializer: S) -> Result<S::Ok, S::Error> {
    let mut bytes = Vec::with_capacity(values.len() * T::BYTES);
    values.iter().for_each(|v| v.put(&mut bytes));
    serializer.serialize_bytes(&bytes)
}

/// Reads back a block that [`serialize`] wrote; a block whose length is not a whole number
/// of values is an error.
pub fn deserialize<'de, T: Flat, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<Vec<T>, D::Error> {
    struct Block<T>(std::marker::PhantomData<T>);
    impl<T: Flat> Visitor<'_> for Block<T> {
        type Value = Vec<T>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "a block of {}-byte values", T::BYTES)
        }
        fn visit_bytes<E: serde::de::Error>(self, bytes: &[u8]) -> Result<Vec<T>, E> {
            if !bytes.len().is_multiple_of(T::BYTES) {
                return Err(E::invalid_length(bytes.len(), &self));
            }
            Ok(bytes.chunks_exact(T::BYTES).map(T::take).collect())
        }
    }
    deserializer.deserialize_bytes(Block(std::marker::PhantomData))
}

/// Arrays of unsigned integers (indices, which are mostly small) as one block of LEB128
/// variable-length numbers, as postcard writes a single one but in one tight loop: as
/// compact as before (Grand Central's 4.4 M triangle indices take 2.6 bytes each, not 4).
pub mod compact {
    use serde::de::{Deserializer, Visitor};
    use serde::ser::Serializer;

    /// A value of a fixed number of `u32`s.
    pub trait Uints: Sized {
        /// Calls `f` with each of its numbers.
        fn each(&self, f: impl FnMut(u32));
        /// Makes one of numbers drawn from `next`; `None` where it runs out.
        fn collect(next: impl FnMut() -> Option<u32>) -> Option<Self>;
    }

    impl Uints for u32 {
        fn each(&self, mut f: impl FnMut(u32)) {
            f(*self)
        }
        fn collect(mut next: impl FnMut() -> Option<u32>) -> Option<u32> {
            next()
        }
    }

    impl<const N: usize> Uints for [u32; N] {
        fn each(&self, f: impl FnMut(u32)) {
            self.iter().copied().for_each(f)
        }
        fn collect(mut next: impl FnMut() -> Option<u32>) -> Option<[u32; N]> {
            let mut out = [0; N];
            for v in &mut out {
                *v = next()?;
            }
            Some(out)
        }
    }

    /// Serialises `values` as one block: their count, then each number in 7-bit groups,
    /// low first, the high bit set on all groups but a number's last.
    pub fn serialize<T: Uints, S: Serializer>(
        values: &[T],
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        let mut bytes = Vec::with_capacity(values.len() * 2 + 5);
        let mut put = |mut v: u32| {
            while v >= 0x80 {
                bytes.push(v as u8 | 0x80);
                v >>= 7;
            }
            bytes.push(v as u8);
        };
        put(u32::try_from(values.len()).expect("fewer than 2^32 values"));
        values.iter().for_each(|v| v.each(&mut put));
        serializer.serialize_bytes(&bytes)
    }

    /// Reads back a block that [`serialize`] wrote; a block that ends inside a value, holds
    /// more than it says, or a number of more than 32 bits is an error.
    pub fn deserialize<'de, T: Uints, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Vec<T>, D::Error> {
        struct Block<T>(std::marker::PhantomData<T>);
        impl<T: Uints> Visitor<'_> for Block<T> {
            type Value = Vec<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a block of variable-length unsigned numbers")
            }
            fn visit_bytes<E: serde::de::Error>(self, bytes: &[u8]) -> Result<Vec<T>, E> {
                let mut at = 0;
                let mut next = || {
                    let mut v = 0u32;
                    for shift in (0..35).step_by(7) {
                        let b = *bytes.get(at)?;
                        at += 1;
                        // The fifth group holds the top 4 bits only.
                        if shift == 28 && b > 0x0f {
                            return None;
                        }
                        v |= ((b & 0x7f) as u32) << shift;
                        if b < 0x80 {
                            return Some(v);
                        }
                    }
                    None
                };
                let bad = || E::custom("a damaged block of numbers");
                let count = next().ok_or_else(bad)? as usize;
                // Each number takes at least a byte: a count beyond the bytes is damage, not
                // a reason to reserve memory.
                if count > bytes.len() {
                    return Err(bad());
                }
                let mut values = Vec::with_capacity(count);
                for _ in 0..count {
                    values.push(T::collect(&mut next).ok_or_else(bad)?);
                }
                if at != bytes.len() {
                    return Err(bad());
                }
                Ok(values)
            }
        }
        deserializer.deserialize_bytes(Block(std::marker::PhantomData))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Arrays {
        #[serde(with = "crate::flat")]
        points: Vec<Vec3>,
        #[serde(with = "crate::flat")]
        uvs: Vec<Vec2>,
        #[serde(with = "crate::flat::compact")]
        triangles: Vec<[u32; 3]>,
        #[serde(with = "crate::flat::compact")]
        ids: Vec<u32>,
    }

    #[test]
    fn blocks_read_back_the_same_bits() {
        let odd = [
            0.0,
            -0.0,
            1.5e-42,
            f32::MAX,
            f32::INFINITY,
            f32::from_bits(0x7fc0_1234),
        ];
        let a = Arrays {
            points: odd.iter().map(|&v| Vec3::new(v, -v, 1.0 / 3.0)).collect(),
            uvs: vec![Vec2::new(0.25, f32::MIN_POSITIVE)],
            triangles: vec![[0, u32::MAX, 7], [127, 128, 16_384]],
            ids: (0..1000).map(|i| i * 4_000_037).collect(),
        };
        let bytes = postcard::to_allocvec(&a).unwrap();
        let b: Arrays = postcard::from_bytes(&bytes).unwrap();
        let bits = |v: &[Vec3]| {
            v.iter()
                .flat_map(|p| p.to_array().map(f32::to_bits))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&a.points), bits(&b.points));
        assert_eq!((a.uvs, a.triangles, a.ids), (b.uvs, b.triangles, b.ids));
    }

    #[test]
    fn small_indices_take_a_byte_each() {
        let a = Arrays {
            points: vec![],
            uvs: vec![],
            triangles: vec![],
            ids: (0..1000).map(|i| i % 128).collect(),
        };
        // Three empty blocks of a byte each (the fixed ones their length, the compact one
        // its length and its count); then the block's length (2 bytes), its count (2) and
        // the numbers.
        assert_eq!(
            postcard::to_allocvec(&a).unwrap().len(),
            1 + 1 + 2 + 2 + 2 + 1000
        );
    }

    #[test]
    fn damaged_blocks_are_refused() {
        let ids = |block: &[u8]| {
            let mut bytes = vec![0, 0, 1, 0, block.len() as u8];
            bytes.extend_from_slice(block);
            postcard::from_bytes::<Arrays>(&bytes).map(|a| a.ids)
        };
        assert_eq!(ids(&[2, 1, 0x81, 0x01]).unwrap(), vec![1, 129]);
        assert_eq!(
            ids(&[1, 0xff, 0xff, 0xff, 0xff, 0x0f]).unwrap(),
            vec![u32::MAX]
        );
        // Ends inside the second value; a byte left over; a number over 32 bits; a count
        // beyond the block.
        for bad in [
            &[2, 1, 0x81][..],
            &[1, 5, 6],
            &[1, 0xff, 0xff, 0xff, 0xff, 0x1f],
            &[0xff, 0xff, 0x03, 1],
        ] {
            assert!(ids(bad).is_err(), "{bad:?}");
        }
        // A fixed block of 7 bytes where each value takes 12.
        let mut bytes = vec![7];
        bytes.extend_from_slice(&[0; 7]);
        bytes.extend_from_slice(&[0, 1, 0, 1, 0]);
        assert!(postcard::from_bytes::<Arrays>(&bytes).is_err());
    }
}

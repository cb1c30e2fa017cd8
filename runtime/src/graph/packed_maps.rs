//! The bounds cache's state maps, packed where they are many: of a map's twelve entries,
//! those that are exactly `0.0`, `-0.0` or `1.0` are named by a 2-bit code and the rest are
//! stored. A plant's maps are mostly turns about one axis, scales and moves along an axis, so
//! most of their entries are such (`palms -D count=100`: 4493 maps in 183 KB, not 431 KB). A
//! map is decoded when it is read, into the same bits it was stored from, so a picture is the
//! same either way; decoding costs a few percent of a plant's time, which a scene of few maps
//! need not pay ([`PackMaps::Auto`]).

use glam::DAffine3;

/// The code of an entry that is stored.
const STORED: u64 = 3;

/// The bits a map's twelve codes take in its head; the offset of its stored entries is above.
const CODE_BITS: u32 = 24;

/// Zeros after the last map's stored entries, so that every map's can be read as 16.
const PADDING: usize = 16;

/// The value of each code but [`STORED`].
const NAMED: [f64; 3] = [0.0, -0.0, 1.0];

/// Whether the bounds cache packs its state maps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PackMaps {
    /// Where they would take more than [`PackMaps::AUTO_ABOVE`] bytes unpacked.
    #[default]
    Auto,
    Always,
    Never,
}

impl PackMaps {
    /// The bytes of unpacked maps above which `Auto` packs them: a scene of many instances
    /// (`fence`: 329 maps, 31.6 KB; `palms`: 275 maps) is packed, one of a few dozen is not.
    pub const AUTO_ABOVE: usize = 16 * 1024;

    fn packs(self, maps: usize) -> bool {
        match self {
            PackMaps::Auto => maps * std::mem::size_of::<DAffine3>() > PackMaps::AUTO_ABOVE,
            PackMaps::Always => true,
            PackMaps::Never => false,
        }
    }
}

/// The state maps of a bounds cache, as they were made or packed.
#[derive(Clone, Debug)]
pub(crate) enum StateMaps {
    Unpacked(Vec<DAffine3>),
    Packed(PackedMaps),
}

impl Default for StateMaps {
    fn default() -> Self {
        StateMaps::Unpacked(vec![])
    }
}

impl StateMaps {
    /// The maps, packed if `pack` says so of them.
    pub(crate) fn new(mut maps: Vec<DAffine3>, pack: PackMaps) -> StateMaps {
        if pack.packs(maps.len()) {
            let mut packed = PackedMaps::default();
            for m in &maps {
                packed.push(m);
            }
            packed.shrink_to_fit();
            StateMaps::Packed(packed)
        } else {
            maps.shrink_to_fit();
            StateMaps::Unpacked(maps)
        }
    }

    /// Map `i`, bit for bit as it was made.
    #[inline(always)]
    pub(crate) fn get(&self, i: u32) -> DAffine3 {
        match self {
            StateMaps::Unpacked(maps) => maps[i as usize],
            StateMaps::Packed(maps) => maps.get(i),
        }
    }

    pub(crate) fn len(&self) -> usize {
        match self {
            StateMaps::Unpacked(maps) => maps.len(),
            StateMaps::Packed(maps) => maps.heads.len(),
        }
    }

    pub(crate) fn is_packed(&self) -> bool {
        matches!(self, StateMaps::Packed(_))
    }

    /// Bytes held.
    pub(crate) fn heap_bytes(&self) -> usize {
        match self {
            StateMaps::Unpacked(maps) => maps.capacity() * std::mem::size_of::<DAffine3>(),
            StateMaps::Packed(maps) => maps.heap_bytes(),
        }
    }
}

/// Maps, packed.
#[derive(Clone, Debug, Default)]
pub(crate) struct PackedMaps {
    /// Per map: its twelve codes (entry `k` of the column-major array in bits `2k..2k+2`),
    /// and where its stored entries start in `stored`.
    heads: Vec<u64>,
    /// The stored entries, map after map, and [`PADDING`] zeros.
    stored: Vec<f64>,
}

impl PackedMaps {
    /// Adds a map; returns its index.
    pub(crate) fn push(&mut self, m: &DAffine3) -> u32 {
        // The next map's entries start where the padding did.
        self.stored
            .truncate(self.stored.len().saturating_sub(PADDING));
        let mut head = (self.stored.len() as u64) << CODE_BITS;
        for (k, v) in m.to_cols_array().into_iter().enumerate() {
            let code = NAMED
                .iter()
                .position(|n| n.to_bits() == v.to_bits())
                .map_or(STORED, |c| c as u64);
            if code == STORED {
                self.stored.push(v);
            }
            head |= code << (2 * k);
        }
        self.stored.extend([0.0; PADDING]);
        self.heads.push(head);
        self.heads.len() as u32 - 1
    }

    /// Map `i`, bit for bit as it was pushed. Inlined at every call site: compiled code reads
    /// each T-node's maps at a site of its own, where the branches on the codes are taken
    /// alike from state to state. (Choosing each entry without a branch was slower, and so
    /// was one code word for all the maps of a node, which also stores more: `BENCHMARKS.md`.)
    #[inline(always)]
    pub(crate) fn get(&self, i: u32) -> DAffine3 {
        let head = self.heads[i as usize];
        let base = (head >> CODE_BITS) as usize;
        // A map's stored entries, and what follows them, are at least 16 long.
        let stored: &[f64; 16] = self.stored[base..base + 16]
            .try_into()
            .expect("a map's stored entries with the padding");
        let mut a = [0.0; 12];
        let mut at = 0;
        for (k, v) in a.iter_mut().enumerate() {
            let code = ((head >> (2 * k)) & 3) as usize;
            if code == STORED as usize {
                *v = stored[at & 15];
                at += 1;
            } else {
                *v = NAMED[code];
            }
        }
        DAffine3::from_cols_array(&a)
    }

    pub(crate) fn shrink_to_fit(&mut self) {
        self.heads.shrink_to_fit();
        self.stored.shrink_to_fit();
    }

    /// Bytes held.
    pub(crate) fn heap_bytes(&self) -> usize {
        self.heads.capacity() * 8 + self.stored.capacity() * 8
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DMat3, DVec3};

    #[test]
    fn a_map_comes_back_bit_for_bit_with_its_zeros_signed() {
        let turn = DAffine3::from_rotation_y(0.7) * DAffine3::from_scale(DVec3::splat(0.3));
        let signed = DAffine3::from_mat3_translation(
            DMat3::from_cols_array(&[1.0, -0.0, 0.0, -0.0, 1.0, 2.5, 0.0, -1.0, 1.0]),
            DVec3::new(-0.0, 0.1, 0.0),
        );
        let all = [turn, signed, DAffine3::IDENTITY, turn.inverse()];
        let mut maps = PackedMaps::default();
        let mut stored = vec![];
        for m in &all {
            maps.push(m);
            stored.push(maps.stored.len() - PADDING);
        }
        for (i, m) in all.iter().enumerate() {
            let back = maps.get(i as u32).to_cols_array().map(f64::to_bits);
            assert_eq!(back, m.to_cols_array().map(f64::to_bits));
        }
        // A turn about y with a scale stores its four sines and cosines and its scale; the
        // signed map 2.5, -1 and 0.1; the identity nothing.
        assert_eq!(stored[..3], [5, 8, 8]);
        maps.shrink_to_fit();
        assert_eq!(maps.heap_bytes(), 4 * 8 + (stored[3] + PADDING) * 8);
    }

    /// `Auto` packs many maps and leaves a few as they are; either way a map comes back
    /// bit for bit.
    #[test]
    fn auto_packs_many_maps_only() {
        let few: Vec<DAffine3> = (1..=10)
            .map(|k| DAffine3::from_rotation_z(k as f64))
            .collect();
        let many: Vec<DAffine3> = (1..=1000)
            .map(|k| DAffine3::from_rotation_z(k as f64))
            .collect();
        assert!(!StateMaps::new(few.clone(), PackMaps::Auto).is_packed());
        assert!(StateMaps::new(few.clone(), PackMaps::Always).is_packed());
        let packed = StateMaps::new(many.clone(), PackMaps::Auto);
        assert!(packed.is_packed());
        assert!(!StateMaps::new(many.clone(), PackMaps::Never).is_packed());
        // A turn about z (by 1, 2, … radians: no sine or cosine is 0 or 1): its z row and
        // column and its move are named, eight entries of twelve.
        assert_eq!(packed.heap_bytes(), 1000 * (8 + 4 * 8) + PADDING * 8);
        for (i, m) in many.iter().enumerate() {
            let back = packed.get(i as u32).to_cols_array().map(f64::to_bits);
            assert_eq!(back, m.to_cols_array().map(f64::to_bits));
        }
    }
}

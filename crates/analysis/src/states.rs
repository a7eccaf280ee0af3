//! The one table of what a classified run is called, marked and coloured
//! in every figure and page: the classifier's [`State`]s, with travelling
//! waves split by their direction (the paper's Fig. 2d is a wave along the
//! axis; the short domain only allowed waves around it).
//!
//! Each category has a mark of one or two letters drawn in its cells, so a
//! state diagram does not rely on colour alone, and a colour from a set
//! chosen so that every pair stays apart (Oklab distance ≥ 0.09) for normal
//! vision and under full protanopia, deuteranopia and tritanopia (Machado,
//! Oliveira & Fernandes 2009); `tests` checks it.

use crate::classify::{Classification, State};
use crate::director_waves::Direction;

/// A category of the state diagrams and the gallery.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Category {
    Stable,
    StationaryStripes,
    StationaryDiamonds,
    Oscillating,
    AxialWave,
    HelicalWave,
    CircumferentialWave,
    Rotating,
    Winding,
    DomainMosaic,
    NotSettled,
}

/// Name, mark and colour of a [`Category`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CategoryInfo {
    pub category: Category,
    pub name: &'static str,
    /// Drawn in the category's cells (one or two letters).
    pub mark: &'static str,
    /// `#rrggbb`.
    pub colour: &'static str,
}

/// Every category in display order (legends list them so).
pub const CATEGORIES: [CategoryInfo; 11] = [
    CategoryInfo {
        category: Category::Stable,
        name: "stable",
        mark: "s",
        colour: "#ffffff",
    },
    CategoryInfo {
        category: Category::StationaryStripes,
        name: "stationary stripes",
        mark: "St",
        colour: "#56b4e9",
    },
    CategoryInfo {
        category: Category::StationaryDiamonds,
        name: "stationary diamonds",
        mark: "D",
        colour: "#009e73",
    },
    CategoryInfo {
        category: Category::Oscillating,
        name: "oscillating",
        mark: "O",
        colour: "#d55e00",
    },
    CategoryInfo {
        category: Category::AxialWave,
        name: "wave along the axis",
        mark: "Wz",
        colour: "#882255",
    },
    CategoryInfo {
        category: Category::HelicalWave,
        name: "helical wave",
        mark: "Wh",
        colour: "#aa4499",
    },
    CategoryInfo {
        category: Category::CircumferentialWave,
        name: "wave around the circumference",
        mark: "Ws",
        colour: "#332288",
    },
    CategoryInfo {
        category: Category::Rotating,
        name: "rotating",
        mark: "R",
        colour: "#ccbb44",
    },
    CategoryInfo {
        category: Category::Winding,
        name: "director winding",
        mark: "Wn",
        colour: "#99ddff",
    },
    CategoryInfo {
        category: Category::DomainMosaic,
        name: "domain mosaic",
        mark: "M",
        colour: "#000000",
    },
    CategoryInfo {
        category: Category::NotSettled,
        name: "not settled by T",
        mark: "?",
        // A light grey-teal: the nearly neutral colour farthest (0.090 in
        // Oklab) from the ten others under all three simulations.
        colour: "#99aaaa",
    },
];

impl Category {
    pub fn info(self) -> &'static CategoryInfo {
        CATEGORIES
            .iter()
            .find(|c| c.category == self)
            .expect("every category is in the table")
    }

    /// Position in [`CATEGORIES`].
    pub fn index(self) -> usize {
        CATEGORIES.iter().position(|c| c.category == self).expect("listed")
    }

    /// The category of a classification: its state, and for a travelling
    /// wave its direction (from the 2-D reading; a wave read from one line
    /// only is placed by that line's axis).
    pub fn of(c: &Classification) -> Category {
        match Category::of_plain_state(c.state) {
            Some(plain) => plain,
            None => match (c.plane_wave, c.wave) {
                (Some(p), _) if p.travelling => match p.direction {
                    Direction::Axial => Category::AxialWave,
                    Direction::Helical => Category::HelicalWave,
                    Direction::Circumferential => Category::CircumferentialWave,
                },
                (_, Some(l)) if l.line == crate::classify::LineKind::DirectorAlongZ => Category::AxialWave,
                _ => Category::CircumferentialWave,
            },
        }
    }

    /// Whether the paper's state name (a [`State::name`]) covers this
    /// category: any travelling wave is the paper's "travelling wave".
    pub fn is_state(self, state: State) -> bool {
        match state {
            State::TravellingWave => matches!(
                self,
                Category::AxialWave | Category::HelicalWave | Category::CircumferentialWave
            ),
            s => Category::of_plain_state(s) == Some(self),
        }
    }

    fn of_plain_state(s: State) -> Option<Category> {
        Some(match s {
            State::Stable => Category::Stable,
            State::StationaryStripes => Category::StationaryStripes,
            State::StationaryDiamonds => Category::StationaryDiamonds,
            State::Oscillating => Category::Oscillating,
            State::Rotating => Category::Rotating,
            State::Winding => Category::Winding,
            State::DomainMosaic => Category::DomainMosaic,
            State::Other => Category::NotSettled,
            State::TravellingWave => return None,
        })
    }
}

/// `#rrggbb` as bytes.
pub fn rgb(hex: &str) -> [u8; 3] {
    let h = hex.trim_start_matches('#');
    let byte = |k: usize| u8::from_str_radix(&h[k..k + 2], 16).expect("a #rrggbb colour");
    [byte(0), byte(2), byte(4)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::colour_vision::{distance, seen, SIMULATIONS};

    /// Every pair of state colours stays apart for normal vision and under
    /// each colour-vision deficiency: Oklab distance ≥ 0.09 (a just-noticeable
    /// difference is ~0.02; ~0.1 separates patches at a glance). The ten
    /// coloured states reach 0.105; 0.09 is what a near-neutral "not settled"
    /// allows (no grey reaches 0.1 from all ten), and every band also carries
    /// its state's mark.
    #[test]
    fn colours_stay_apart_under_colour_vision_deficiency() {
        for (name, m) in SIMULATIONS {
            for (i, a) in CATEGORIES.iter().enumerate() {
                for b in &CATEGORIES[i + 1..] {
                    let d = distance(seen(rgb(a.colour), m), seen(rgb(b.colour), m));
                    assert!(d >= 0.09, "{name}: {} and {} are {d:.3} apart", a.name, b.name);
                }
            }
        }
    }

    /// Marks and names are unique: a cell reads without colour.
    #[test]
    fn marks_and_names_are_unique() {
        for (i, a) in CATEGORIES.iter().enumerate() {
            for b in &CATEGORIES[i + 1..] {
                assert_ne!(a.mark, b.mark);
                assert_ne!(a.name, b.name);
            }
            assert_eq!(a.category.index(), i);
        }
    }
}

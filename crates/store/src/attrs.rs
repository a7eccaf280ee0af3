//! Root attributes from one table per struct: [`root_attrs!`] declares a
//! struct with, for each field, the attribute it is stored as, and generates
//! both the writer and the reader from that one list, so an attribute's name
//! and type are said once. What formats 1–2 wrote for "none" (`−1`, the
//! string `"unknown"`; an absent attribute since format 3) is read here
//! ([`Sentinel`]); their other spellings, counts as `f64` and flags as
//! strings, are read by `ResultReader::attr_u64` and `attr_bool`, which
//! every table's reader goes through.

use crate::{ResultReader, ResultWriter, StoreError};

/// A value stored as one root attribute.
pub trait Attr: Sized {
    fn write(w: &ResultWriter, name: &str, value: &Self) -> Result<(), StoreError>;
    fn read(r: &ResultReader, name: &str) -> Result<Self, StoreError>;
}

/// The types the reader and writer store as they are: one method pair each.
macro_rules! direct_attr {
    ($($ty:ty: $write:ident, $read:ident;)*) => {$(
        impl Attr for $ty {
            fn write(w: &ResultWriter, name: &str, value: &$ty) -> Result<(), StoreError> {
                w.$write("/", name, *value)
            }
            fn read(r: &ResultReader, name: &str) -> Result<$ty, StoreError> {
                r.$read(name)
            }
        }
    )*};
}

direct_attr! {
    f64: attr_f64, attr_f64;
    u64: attr_u64, attr_u64;
    i64: attr_i64, attr_i64;
    bool: attr_bool, attr_bool;
}

impl Attr for String {
    fn write(w: &ResultWriter, name: &str, value: &String) -> Result<(), StoreError> {
        w.attr_str("/", name, value)
    }
    fn read(r: &ResultReader, name: &str) -> Result<String, StoreError> {
        r.attr_str(name)
    }
}

/// Narrower counts, stored as `u64` and checked on the way back.
macro_rules! narrow_count_attr {
    ($($ty:ty),*) => {$(
        impl Attr for $ty {
            fn write(w: &ResultWriter, name: &str, value: &$ty) -> Result<(), StoreError> {
                w.attr_u64("/", name, *value as u64)
            }
            fn read(r: &ResultReader, name: &str) -> Result<$ty, StoreError> {
                let v = r.attr_u64(name)?;
                <$ty>::try_from(v).map_err(|_| out_of_range(r, name, v))
            }
        }
    )*};
}

narrow_count_attr!(u32, usize);

/// An optional value: absent when `None`. Formats 1–2 wrote a value for
/// "none" instead ([`Sentinel::read_legacy`]): `−1` for the optional numbers
/// (`tolerance`, `resumed_from_step`) and the string `"unknown"` for the
/// optional flag `git_dirty`.
impl<T: Attr + Sentinel> Attr for Option<T> {
    fn write(w: &ResultWriter, name: &str, value: &Option<T>) -> Result<(), StoreError> {
        match value {
            Some(v) => T::write(w, name, v),
            None => Ok(()),
        }
    }
    fn read(r: &ResultReader, name: &str) -> Result<Option<T>, StoreError> {
        if !r.has_attr("/", name) {
            return Ok(None);
        }
        if r.format_version()? < 3 {
            return T::read_legacy(r, name);
        }
        T::read(r, name).map(Some)
    }
}

/// How formats 1–2 wrote an optional value that is present.
pub trait Sentinel: Sized {
    fn read_legacy(r: &ResultReader, name: &str) -> Result<Option<Self>, StoreError>;
}

impl Sentinel for f64 {
    /// Negative: none (`tolerance = −1` for fixed steps).
    fn read_legacy(r: &ResultReader, name: &str) -> Result<Option<f64>, StoreError> {
        let v = r.attr_f64(name)?;
        Ok((v >= 0.0).then_some(v))
    }
}

impl Sentinel for u64 {
    /// Negative: none (`resumed_from_step = −1` when never interrupted).
    fn read_legacy(r: &ResultReader, name: &str) -> Result<Option<u64>, StoreError> {
        let v = r.attr_f64(name)?;
        Ok((v >= 0.0).then_some(v as u64))
    }
}

impl Sentinel for bool {
    /// `"unknown"`: none (`git_dirty` outside a checkout).
    fn read_legacy(r: &ResultReader, name: &str) -> Result<Option<bool>, StoreError> {
        if r.attr_str(name).is_ok_and(|s| s == "unknown") {
            return Ok(None);
        }
        r.attr_bool(name).map(Some)
    }
}

fn out_of_range(r: &ResultReader, name: &str, v: u64) -> StoreError {
    StoreError::Format {
        path: r.path().to_path_buf(),
        message: format!("attribute {name}: {v} is out of range"),
    }
}

/// A struct of root attributes, one attribute per field: written and read
/// by the code [`root_attrs!`] generates from its table.
pub trait RootAttrs: Sized {
    /// The attributes' names, in the table's order (nested structs' included).
    fn names() -> Vec<&'static str>;
    fn write_attrs(&self, w: &ResultWriter) -> Result<(), StoreError>;
    fn read_attrs(r: &ResultReader) -> Result<Self, StoreError>;
}

/// Declares a struct of root attributes and implements [`RootAttrs`] for it
/// from the same table: each field as `name: Type = "attribute"`, an
/// optional `or default` (a value read when the attribute is absent, for an
/// attribute older files lack), and after the fields, in `nested { … }`,
/// fields whose types are themselves [`RootAttrs`] (their attributes on the
/// same root).
///
/// ```ignore
/// store::root_attrs! {
///     /// The shell of eq. (11).
///     #[derive(Clone, Debug, PartialEq)]
///     pub struct ShellAttrs {
///         pub h_prime: f64 = "h_prime",
///         pub geometry: String = "geometry",
///     }
/// }
/// ```
#[macro_export]
macro_rules! root_attrs {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $( $(#[$fmeta:meta])* $fvis:vis $field:ident : $ty:ty = $attr:literal $(or $default:expr)? ),* $(,)?
        }
        $( nested { $( $(#[$nmeta:meta])* $nvis:vis $nfield:ident : $nty:ty ),* $(,)? } )?
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $( $(#[$fmeta])* $fvis $field: $ty, )*
            $($( $(#[$nmeta])* $nvis $nfield: $nty, )*)?
        }

        impl $crate::attrs::RootAttrs for $name {
            fn names() -> Vec<&'static str> {
                #[allow(unused_mut)]
                let mut names = vec![$($attr),*];
                $($( names.extend(<$nty as $crate::attrs::RootAttrs>::names()); )*)?
                names
            }

            fn write_attrs(&self, w: &$crate::ResultWriter) -> ::core::result::Result<(), $crate::StoreError> {
                $( <$ty as $crate::attrs::Attr>::write(w, $attr, &self.$field)?; )*
                $($( $crate::attrs::RootAttrs::write_attrs(&self.$nfield, w)?; )*)?
                ::core::result::Result::Ok(())
            }

            fn read_attrs(r: &$crate::ResultReader) -> ::core::result::Result<Self, $crate::StoreError> {
                ::core::result::Result::Ok($name {
                    $( $field: $crate::root_attrs!(@read r, $ty, $attr $(, $default)?), )*
                    $($( $nfield: <$nty as $crate::attrs::RootAttrs>::read_attrs(r)?, )*)?
                })
            }
        }
    };
    (@read $r:ident, $ty:ty, $attr:literal) => {
        <$ty as $crate::attrs::Attr>::read($r, $attr)?
    };
    (@read $r:ident, $ty:ty, $attr:literal, $default:expr) => {
        if $r.has_attr("/", $attr) {
            <$ty as $crate::attrs::Attr>::read($r, $attr)?
        } else {
            $default
        }
    };
}

#[cfg(test)]
mod tests {
    use super::RootAttrs;
    use crate::{Provenance, Store};

    crate::root_attrs! {
        /// Every attribute type, an optional one present and one absent, a
        /// default for an absent attribute, and a nested table.
        #[derive(Clone, Debug, PartialEq)]
        struct Everything {
            x: f64 = "x",
            count: u64 = "count",
            small: u32 = "small",
            n: usize = "n",
            signed: i64 = "signed",
            flag: bool = "flag",
            text: String = "text",
            present: Option<f64> = "present",
            absent: Option<u64> = "absent",
            late: String = "added_later" or "before it existed".to_string(),
        }
        nested {
            inner: Inner,
        }
    }

    crate::root_attrs! {
        #[derive(Clone, Debug, PartialEq)]
        struct Inner {
            y: f64 = "inner_y",
        }
    }

    fn everything() -> Everything {
        Everything {
            x: -1.5,
            count: 1 << 40,
            small: 7,
            n: 12,
            signed: -3,
            flag: true,
            text: "ψ = 45°".into(),
            present: Some(2.5),
            absent: None,
            late: "written".into(),
            inner: Inner { y: 0.25 },
        }
    }

    /// Writes `value` (and the provenance) into a committed result; returns
    /// the store and the hash.
    fn committed(dir: &std::path::Path, write: impl FnOnce(&crate::ResultWriter)) -> (Store, String, Provenance) {
        let store = Store::open(dir).unwrap();
        let hash = crate::content_hash(&serde_json::json!({"attrs": 1}));
        let pending = store.begin(&hash).unwrap();
        write(&pending.writer());
        let prov = Provenance {
            hash: hash.clone(),
            kind: "test".into(),
            numerics_version: 3,
            resolved_spec: "{}".into(),
            experiment_id: "t".into(),
            profile: "quick".into(),
            manifest_path: "m.toml".into(),
            manifest_text: "[experiment]\nid = \"t\"\n".into(),
            overrides: "model.zeta=-0.03".into(),
            threads: 2,
            wall_time_s: 0.5,
            created_utc: crate::provenance::now_utc(),
            build: crate::BuildInfo::collect(std::path::Path::new(".")),
        };
        pending.commit(&prov).unwrap();
        (store, hash, prov)
    }

    #[test]
    fn a_table_writes_what_it_reads_back() {
        let dir = tempfile::tempdir().unwrap();
        let v = everything();
        let (store, hash, prov) = committed(dir.path(), |w| v.write_attrs(w).unwrap());
        let r = store.open_result(&hash).unwrap();
        assert_eq!(Everything::read_attrs(&r).unwrap(), v);
        assert!(!r.has_attr("/", "absent"), "None is no attribute");
        assert_eq!(
            r.attr_f64("inner_y").unwrap(),
            0.25,
            "nested attributes on the same root"
        );
        assert_eq!(Everything::names().len(), 11);
        // The provenance through its own table, beside where it is written.
        assert_eq!(Provenance::read(&r).unwrap(), prov);
    }

    crate::root_attrs! {
        #[derive(Clone, Debug, PartialEq)]
        struct Optionals {
            tolerance: Option<f64> = "tolerance",
            resumed: Option<u64> = "resumed_from_step",
            dirty: Option<bool> = "git_dirty",
        }
    }

    /// A format-2 file's ways of saying "none" (`−1`, `"unknown"`) and its
    /// present values (an `f64` count, a string flag) read as today's.
    #[test]
    fn format_2_sentinels_read_as_absent_values() {
        let dir = tempfile::tempdir().unwrap();
        let legacy = |tolerance: f64, resumed: f64, dirty: &str| {
            let path = dir.path().join(format!("{tolerance}-{dirty}.h5"));
            {
                let f = hdf5::File::create(&path).unwrap();
                let put = |name: &str, v: f64| f.new_attr::<f64>().create(name).unwrap().write_scalar(&v).unwrap();
                put("format_version", 2.0);
                put("tolerance", tolerance);
                put("resumed_from_step", resumed);
                let s: hdf5::types::VarLenUnicode = dirty.parse().unwrap();
                f.new_attr::<hdf5::types::VarLenUnicode>()
                    .create("git_dirty")
                    .unwrap()
                    .write_scalar(&s)
                    .unwrap();
            }
            Optionals::read_attrs(&crate::ResultReader::open(&path).unwrap()).unwrap()
        };
        let none = Optionals {
            tolerance: None,
            resumed: None,
            dirty: None,
        };
        assert_eq!(legacy(-1.0, -1.0, "unknown"), none);
        assert_eq!(
            legacy(1e-5, 120.0, "true"),
            Optionals {
                tolerance: Some(1e-5),
                resumed: Some(120),
                dirty: Some(true)
            }
        );
    }

    #[test]
    fn an_absent_attribute_reads_as_its_default_and_a_missing_one_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let v = everything();
        let (store, hash, _) = committed(dir.path(), |w| {
            v.write_attrs(w).unwrap();
        });
        let r = store.open_result(&hash).unwrap();
        assert_eq!(Everything::read_attrs(&r).unwrap().late, "written");
        let dir2 = tempfile::tempdir().unwrap();
        let (store2, hash2, _) = committed(dir2.path(), |w| {
            // Everything but `added_later` and `inner_y`.
            for name in Everything::names()
                .iter()
                .filter(|n| **n != "added_later" && **n != "inner_y")
            {
                match *name {
                    "text" => w.attr_str("/", name, "t").unwrap(),
                    "flag" => w.attr_bool("/", name, false).unwrap(),
                    "signed" => w.attr_i64("/", name, -1).unwrap(),
                    "absent" => {}
                    "x" | "present" => w.attr_f64("/", name, 1.0).unwrap(),
                    _ => w.attr_u64("/", name, 1).unwrap(),
                }
            }
            w.attr_f64("/", "inner_y", 3.0).unwrap();
        });
        let r2 = store2.open_result(&hash2).unwrap();
        let back = Everything::read_attrs(&r2).unwrap();
        assert_eq!(back.late, "before it existed");
        assert_eq!(Inner::read_attrs(&r2).unwrap().y, 3.0);
        let dir3 = tempfile::tempdir().unwrap();
        let (store3, hash3, _) = committed(dir3.path(), |w| w.attr_f64("/", "x", 1.0).unwrap());
        let e = Everything::read_attrs(&store3.open_result(&hash3).unwrap()).unwrap_err();
        assert!(e.to_string().contains("count"), "names the missing attribute: {e}");
    }
}

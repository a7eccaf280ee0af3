//! The content digest of a result file: SHA-256 over
//! every dataset and every attribute, in a canonical order, read back
//! through HDF5 — so a changed byte anywhere (a value, a shape, an
//! attribute, a dataset deleted or added) changes it. Written as the root
//! attribute [`DIGEST_ATTR`] when a result is committed, and recomputed to
//! verify it before the result is used. The chunked datasets carry HDF5's
//! Fletcher-32 filter too, so a damaged chunk fails to read with a clear
//! cause rather than decompressing to garbage.
//!
//! The canonical stream: for each group (root first, then sub-groups by
//! name), its attributes by name (except the digest itself) as
//! `A <path>@<name> <type> <shape> <bytes>`, then its datasets by name as
//! `D <path> <type> <shape> <bytes>`, numbers little-endian, strings as
//! their UTF-8 bytes with their lengths. Dimension scales enter as
//! `S <path> <dim> [<scale paths>]`, not through the attributes HDF5 keeps
//! them in (those hold file addresses).

use crate::scales::{attached, RESERVED_ATTRS};
use hdf5::types::{FloatSize, IntSize, TypeDescriptor, VarLenUnicode};
use sha2::{Digest, Sha256};

/// The root attribute holding the digest.
pub(crate) const DIGEST_ATTR: &str = "content_digest";

fn type_name(t: &TypeDescriptor) -> Result<&'static str, String> {
    Ok(match t {
        TypeDescriptor::Float(FloatSize::U8) => "f64",
        TypeDescriptor::Float(FloatSize::U4) => "f32",
        TypeDescriptor::Integer(IntSize::U8) => "i64",
        TypeDescriptor::Integer(IntSize::U4) => "i32",
        TypeDescriptor::Unsigned(IntSize::U8) => "u64",
        TypeDescriptor::Unsigned(IntSize::U4) => "u32",
        TypeDescriptor::Unsigned(IntSize::U1) => "u8",
        TypeDescriptor::Boolean => "bool",
        TypeDescriptor::VarLenUnicode => "str",
        other => return Err(format!("a type the digest does not know: {other:?}")),
    })
}

/// Feeds `name`, type, shape and the values of a container (dataset or
/// attribute) into `h`.
fn feed(h: &mut Sha256, tag: &str, name: &str, c: &hdf5::Container) -> Result<(), String> {
    let td = c
        .dtype()
        .and_then(|d| d.to_descriptor())
        .map_err(|e| format!("{name}: {e}"))?;
    let ty = type_name(&td).map_err(|e| format!("{name}: {e}"))?;
    let shape = c.shape();
    h.update(format!("{tag} {name} {ty} {shape:?} ").as_bytes());
    let err = |e: hdf5::Error| format!("{name}: {e}");
    match ty {
        "f64" => c
            .read_raw::<f64>()
            .map_err(err)?
            .iter()
            .for_each(|x| h.update(x.to_le_bytes())),
        "f32" => c
            .read_raw::<f32>()
            .map_err(err)?
            .iter()
            .for_each(|x| h.update(x.to_le_bytes())),
        "i64" => c
            .read_raw::<i64>()
            .map_err(err)?
            .iter()
            .for_each(|x| h.update(x.to_le_bytes())),
        "i32" => c
            .read_raw::<i32>()
            .map_err(err)?
            .iter()
            .for_each(|x| h.update(x.to_le_bytes())),
        "u64" => c
            .read_raw::<u64>()
            .map_err(err)?
            .iter()
            .for_each(|x| h.update(x.to_le_bytes())),
        "u32" => c
            .read_raw::<u32>()
            .map_err(err)?
            .iter()
            .for_each(|x| h.update(x.to_le_bytes())),
        "u8" => h.update(c.read_raw::<u8>().map_err(err)?),
        "bool" => c
            .read_raw::<bool>()
            .map_err(err)?
            .iter()
            .for_each(|x| h.update([u8::from(*x)])),
        _ => c.read_raw::<VarLenUnicode>().map_err(err)?.iter().for_each(|s| {
            h.update((s.len() as u64).to_le_bytes());
            h.update(s.as_bytes());
        }),
    }
    h.update(b"\n");
    Ok(())
}

fn group(h: &mut Sha256, g: &hdf5::Group, path: &str) -> Result<(), String> {
    let mut attrs = g.attr_names().map_err(|e| format!("{path}: {e}"))?;
    attrs.sort();
    for a in attrs.iter().filter(|a| !(path == "/" && *a == DIGEST_ATTR)) {
        let at = g.attr(a).map_err(|e| format!("{path}@{a}: {e}"))?;
        feed(h, "A", &format!("{path}@{a}"), &at)?;
    }
    let mut names = g.member_names().map_err(|e| format!("{path}: {e}"))?;
    names.sort();
    let child = |n: &str| {
        if path == "/" {
            format!("/{n}")
        } else {
            format!("{path}/{n}")
        }
    };
    for n in &names {
        if let Ok(d) = g.dataset(n) {
            let mut dattrs = d.attr_names().map_err(|e| format!("{}: {e}", child(n)))?;
            dattrs.sort();
            for a in dattrs.iter().filter(|a| !RESERVED_ATTRS.contains(&a.as_str())) {
                let at = d.attr(a).map_err(|e| format!("{}@{a}: {e}", child(n)))?;
                feed(h, "A", &format!("{}@{a}", child(n)), &at)?;
            }
            feed(h, "D", &child(n), &d)?;
            for (dim, names) in attached(&d)?.iter().enumerate().filter(|(_, v)| !v.is_empty()) {
                h.update(format!("S {} {dim} {names:?}\n", child(n)).as_bytes());
            }
        }
    }
    for n in &names {
        if let Ok(sub) = g.group(n) {
            group(h, &sub, &child(n))?;
        }
    }
    Ok(())
}

/// The digest of everything in `file` but the digest attribute, as hex; an
/// error names the object that could not be read (a failed Fletcher-32
/// check among them).
pub fn content_digest(file: &hdf5::File) -> Result<String, String> {
    let mut h = Sha256::new();
    group(&mut h, file, "/")?;
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

//! `paraview`: the deformed shell of a run as an XDMF view for ParaView.

use crate::flags::ParaviewArgs;
use anyhow::Result;
use pipeline::context::Context;
use pipeline::point::one_simulation_point;
use store::Store;

pub fn run(ctx: &Context, a: ParaviewArgs) -> Result<i32> {
    paraview(ctx, &a.experiment, a.point.as_deref(), &a.profile)
}

/// `cargo xtask paraview`: the deformed shell of a run for ParaView.
fn paraview(ctx: &Context, experiment: &str, point: Option<&str>, profile: &str) -> Result<i32> {
    let store = Store::open(&ctx.cache)?;
    let found = one_simulation_point(ctx, &store, "paraview", experiment, point, profile)?;
    pipeline::xdmf::ensure_fields_xdmf(&store, found.hash())?;
    let xmf = pipeline::xdmf::write_view(&store, found.hash())?;
    println!("{}", xmf.display());
    ctx.say(format!(
        "{}: the deformed shell, w, ψ and the director for ParaView (open the .xmf with the XDMF reader)",
        found.label()
    ));
    Ok(0)
}

//! `bench`: solver speed against the machine's memory bandwidth (see
//! [`crate::bench`]).

use crate::flags::BenchArgs;
use anyhow::Result;

pub fn run(a: BenchArgs) -> Result<i32> {
    Ok(crate::bench::run(a.quick))
}

//! `bench`: solver speed against the machine's memory bandwidth (see
//! [`crate::bench`]).

use crate::flags::BenchArgs;
use anyhow::Result;

pub fn run(a: BenchArgs) -> Result<i32> {
    match &a.exponential {
        Some(result) => crate::bench_exponential::run(result, &a.steps, a.span),
        None if a.side_by_side => Ok(crate::bench_side_by_side::run(a.quick)),
        None => Ok(crate::bench::run(a.quick)),
    }
}

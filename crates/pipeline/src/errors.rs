//! An error chain as one line for a person: every command's error message,
//! and what the pipeline records of a failure that is not its own (a Slurm
//! submission that failed, for each of its jobs).

/// An error chain as one line for a person: each cause once (an error
/// whose text already holds its source's is not followed by it again —
/// `{e:#}` printed such causes twice), HDF5's write report cut to what
/// failed and why, and any word longer than 256 characters (a pasted value
/// of 100 000 digits) cut to its start and length; paths stay whole.
pub fn describe(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let msg = condense(&cause.to_string());
        if msg.is_empty() || out.contains(&msg) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&msg);
    }
    out
}

/// At most this many characters of one error line.
const MAX_ERROR_CHARS: usize = 1500;

fn condense(msg: &str) -> String {
    let words: Vec<String> = msg
        .split(' ')
        .map(|w| {
            let n = w.chars().count();
            if n > 256 {
                format!("{}… ({n} characters)", w.chars().take(60).collect::<String>())
            } else {
                w.to_string()
            }
        })
        .collect();
    let mut s = words.join(" ");
    // HDF5's low-level write report ("file write failed: time = …,
    // filename = …, file descriptor = 6, errno = 28, error message = 'No
    // space left on device', buf = 0x…, …"): the system's words say it.
    if let (Some(at), Some(m)) = (s.find(": time = "), s.find("error message = '")) {
        let reason = s[m + 17..].split('\'').next().unwrap_or("").to_string();
        let errno = s
            .split("errno = ")
            .nth(1)
            .and_then(|e| e.split(',').next())
            .unwrap_or("?")
            .to_string();
        s = format!("{}: {reason} (errno {errno})", &s[..at]);
    }
    if s.chars().count() > MAX_ERROR_CHARS {
        s = format!(
            "{}… (cut at {MAX_ERROR_CHARS} characters)",
            s.chars().take(MAX_ERROR_CHARS).collect::<String>()
        );
    }
    s
}

#[cfg(test)]
mod tests {
    /// HDF5's report of a full disk, as a 1.5 MB tmpfs gave it: one line
    /// with what failed and the system's reason, not 600 characters.
    #[test]
    fn an_hdf5_disk_full_report_is_cut_to_what_failed_and_why() {
        let raw = "/c/runs/.a.h5.1.2.26.partial: HDF5: H5Fflush(): unable to flush file's cached information: file write failed: time = Mon Dec 21 17:02:27 2026\n, filename = '/c/runs/.a.h5.1.2.26.partial', file descriptor = 6, errno = 28, error message = 'No space left on device', buf = 0x55698e38edd0, total write size = 2688, bytes this sub-write = 2688, bytes actually written = 18446744073709551615, offset = 0";
        assert_eq!(
            super::condense(raw),
            "/c/runs/.a.h5.1.2.26.partial: HDF5: H5Fflush(): unable to flush file's cached information: file write failed: No space left on device (errno 28)"
        );
    }

    #[test]
    fn a_huge_value_is_cut_and_a_cause_already_said_is_not_repeated() {
        let digits = "1".repeat(100_000);
        let inner = std::io::Error::other(format!("bad value {digits}"));
        let outer = anyhow::Error::new(inner).context(format!("--set model.zeta={digits}"));
        let said = super::describe(&outer);
        assert!(said.len() < 400, "{} bytes", said.len());
        assert_eq!(said.matches(" characters)").count(), 2, "{said}");
        let io = std::io::Error::other("disk full");
        let e = anyhow::Error::new(io).context("writing x: disk full");
        assert_eq!(super::describe(&e), "writing x: disk full");
    }
}

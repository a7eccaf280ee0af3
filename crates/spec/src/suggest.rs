//! "Did you mean": the name a mistyped id or manifest key most likely
//! meant, so that an error names one candidate instead of listing them all.

/// The candidates within a small edit distance of `typed` (a third of its
/// length, at least 2), closest first, ties kept. A candidate with a
/// `-suffix` (`fig2a-surface`) is also compared by its head (`fig2a`), so
/// that a short id typed wrong (`fig2z`) meets the ids of its figure.
pub fn close_to<'a>(typed: &str, candidates: &[&'a str]) -> Vec<&'a str> {
    let limit = (typed.chars().count() / 3).max(2);
    let mut scored: Vec<(usize, &str)> = candidates
        .iter()
        .map(|c| {
            let head = c.split('-').next().unwrap_or(c);
            (edit_distance(typed, c).min(edit_distance(typed, head)), *c)
        })
        .filter(|(d, _)| *d <= limit)
        .collect();
    scored.sort();
    let best = scored.first().map_or(0, |s| s.0);
    scored.into_iter().filter(|s| s.0 == best).map(|s| s.1).collect()
}

/// Levenshtein distance over characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let here = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(row[j + 1] + 1);
            prev = here;
        }
    }
    row[b.len()]
}

/// "; did you mean `x`?" for the candidates close to `typed`, or nothing.
pub(crate) fn did_you_mean(typed: &str, candidates: &[&str]) -> String {
    match close_to(typed, candidates).as_slice() {
        [] => String::new(),
        close => format!(
            "; did you mean {}?",
            close.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(" or ")
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mistyped_id_finds_the_one_it_meant() {
        let ids = [
            "fig1d",
            "fig1e",
            "fig2a-surface",
            "fig2b-orientation",
            "fig2d-kymograph",
        ];
        assert_eq!(close_to("fig2a-surfce", &ids), ["fig2a-surface"]);
        assert_eq!(close_to("fig2b-orientaton", &ids), ["fig2b-orientation"]);
        assert_eq!(close_to("fig1x", &ids), ["fig1d", "fig1e"]);
        assert_eq!(
            close_to("fig2z", &ids),
            ["fig2a-surface", "fig2b-orientation", "fig2d-kymograph"]
        );
        assert!(close_to("something-else", &ids).is_empty());
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn a_mistyped_key_gets_one_suggestion() {
        let keys = ["E", "nu", "h", "R", "zeta", "lambda", "pressure"];
        assert_eq!(did_you_mean("lamda", &keys), "; did you mean `lambda`?");
        assert_eq!(did_you_mean("colour", &keys), "");
    }
}

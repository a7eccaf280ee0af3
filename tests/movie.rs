//! `cargo xtask movie`: every saved frame becomes one
//! frame of the animation, time-stamped, as an animated PNG here and as MP4
//! when `ffmpeg` is present (`make test` installs it; without it that half
//! says so and is skipped). A bad point label is a clear error.

use workspace_tests::scratch;

const MANIFEST: &str = r#"
[experiment]
id = "tiny-movie"
title = "a tiny run"

[model]
zeta = -0.04
lambda = -0.05
pressure = 0.0

[grid]
nz = 16
ns = 64
lz = 32.0

[time]
scheme = "fd2-euler"
dt = 0.2
t_end = 400.0
save_every = 40.0

[initial]
nematic = "disordered"
disorder = { amplitude = 0.1, seed = 2 }
noise = { fields = ["w"], amplitude = 1e-3, seed = 2 }

[sweep]
labels = ["a", "b.2"]
lambda = [-0.05, 0.01]
"#;

/// The `acTL` chunk's frame count of an animated PNG.
fn apng_frames(bytes: &[u8]) -> u32 {
    let at = bytes.windows(4).position(|w| w == b"acTL").expect("an animated PNG");
    u32::from_be_bytes(bytes[at + 4..at + 8].try_into().unwrap())
}

#[test]
fn a_movie_has_one_frame_per_saved_frame() {
    let s = scratch![];
    std::fs::write(s.manifest("tiny-movie.toml"), MANIFEST).unwrap();
    // A sweep needs a point; an unknown one is named in the error.
    let r = s.cli(&["movie", "tiny-movie"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("--point") && r.stderr.contains("a, b"),
        "{}",
        r.stderr
    );
    let r = s.cli(&["movie", "tiny-movie", "--point", "c"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("no point labelled \"c\""), "{}", r.stderr);

    let out = s.cli(&["movie", "tiny-movie", "--point", "a", "--apng"]).ok();
    let path = std::path::PathBuf::from(out.stdout.trim());
    assert_eq!(path, s.path("figures/tiny-movie-a.apng"));
    let bytes = std::fs::read(&path).unwrap();
    // Frames at t = 0, 40, …, 400: eleven.
    assert_eq!(apng_frames(&bytes), 11);
    assert!(bytes.windows(11).any(|w| w == b"tiny-movie "), "provenance in the file");
    // The run was computed for the movie and is now cached.
    let elsewhere = s.path("elsewhere.apng");
    let again = s
        .cli(&[
            "movie",
            "tiny-movie",
            "--point",
            "a",
            "--apng",
            "--out",
            elsewhere.to_str().unwrap(),
        ])
        .ok();
    assert_eq!(again.stdout.trim(), elsewhere.to_str().unwrap());
    assert_eq!(apng_frames(&std::fs::read(&elsewhere).unwrap()), 11);

    let ffmpeg = std::process::Command::new("ffmpeg").arg("-version").output();
    if ffmpeg.is_err() {
        eprintln!("ffmpeg is not installed: the MP4 half of this test is skipped (make test installs it)");
        return;
    }
    let out = s.cli(&["movie", "tiny-movie", "--point", "a"]).ok();
    let mp4 = std::path::PathBuf::from(out.stdout.trim());
    assert_eq!(mp4.extension().unwrap(), "mp4");
    let probe = std::process::Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args(["-show_entries", "stream=nb_read_frames", "-of", "csv=p=0"])
        .arg(&mp4)
        .output()
        .expect("ffprobe comes with ffmpeg");
    assert_eq!(String::from_utf8_lossy(&probe.stdout).trim(), "11");
}

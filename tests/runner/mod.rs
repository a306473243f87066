//! Running the `slvd` binary from the integration tests (kept apart from `common`, which the
//! library's unit tests include too, where the binary is not built).

/// Run the `slvd` binary with `args`, `stdin` as its standard input. slvd may exit on bad
/// arguments before reading its input: a closed pipe is no error here.
pub fn slvd_with_input(args: &[&str], stdin: &str) -> std::process::Output {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_slvd"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the slvd binary runs");
    let written = child.stdin.take().unwrap().write_all(stdin.as_bytes());
    if let Err(error) = written {
        assert_eq!(error.kind(), std::io::ErrorKind::BrokenPipe, "{error}");
    }
    child.wait_with_output().unwrap()
}

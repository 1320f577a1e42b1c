//! The `aerate` command.

fn main() -> std::process::ExitCode {
    aerate::cli::main()
}

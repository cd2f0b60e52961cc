use clap::Parser;

mod cli;

fn main() -> std::process::ExitCode {
    cli::restore_sigpipe();
    let args = match cli::Cli::try_parse() {
        Ok(a) => a,
        Err(e) => {
            // Help and --version go to stdout with 0; real usage errors exit 64.
            let code = if e.use_stderr() { cli::exit::Exit::Usage.code() } else { 0 };
            let _ = e.print();
            return std::process::ExitCode::from(code);
        }
    };
    match cli::run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::from(cli::exit::classify(&e).code())
        }
    }
}

//! The `nlcsg` command: render a built-in model, or list them.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Err(e) = nlcsg::cli::run(&args) {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

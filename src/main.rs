//! The `nlcsg` command: render a built-in model or a model file, list or check models.

fn main() {
    nlcsg::cli::exit_on_error(nlcsg::cli::run(std::env::args_os().skip(1)));
}

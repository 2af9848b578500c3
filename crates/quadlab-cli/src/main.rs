//! `quadlab`, the command-line interface of FORMATS §5: argument parsing
//! (clap) and the commands, one file each. Each command reads its files,
//! calls quadlab-core, writes its output: data on stdout, messages on stderr
//! as one to three lines. It holds no numerics of its own.
//!
//! Exit codes: 0 on success; 2 on a usage error (an unknown command or
//! option, a missing required option, an option's value that is not what
//! it expects); 1 when the input is bad or the work fails (a file that does
//! not read or validate, a flight that diverged, ...). `quadlab help`,
//! `quadlab COMMAND --help` (or `-h`) and `quadlab --version` print on
//! stdout and exit 0; a bare `quadlab` prints the usage on stderr, exit 2.
//!
//! clap's own error reports are several lines long; [`usage_message`] turns
//! each into quadlab's one line (`simulate: unknown option --speed`,
//! `option --dt needs a value`, ...) with a pointer to the command's help.

mod diagnose;
mod fit;
mod fly;
mod inertia;
mod simulate;

use clap::error::{ContextKind, ContextValue, ErrorKind};
use clap::{CommandFactory, Parser, Subcommand};
use quadlab_core::{Error, Params};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    std::process::exit(run(&args));
}

/// `quadlab app`: the desktop window is the page's binary, not the CLI's.
const DESKTOP: &str = "app: the desktop window is the page's own binary: run \
     `cargo run --release --features desktop` in quadlab's top folder, or open the page (scripts/serve.sh)";

const AFTER_HELP: &str = "\
Parameters (--params) may name a built-in preset instead of a file; `quadlab presets` lists them.
File formats, frames and units (SI throughout): docs/FORMATS.md.
Exit codes: 0 success, 1 bad input or failed work, 2 usage error.

Examples:
  quadlab fly --params luukkonen-450 --scenario step-z --out x.csv
  quadlab simulate --params luukkonen-450 --inputs x.csv --out replay.csv
  quadlab help fly";

/// quadlab: a quadcopter lab. 6-DOF dynamics, closed-loop flight, fits of
/// bench data and diagnosis of logs.
#[derive(Parser)]
#[command(
    name = "quadlab",
    version,
    about = "quadlab: a quadcopter lab (6-DOF dynamics, control, identification, diagnosis)",
    after_help = AFTER_HELP,
    arg_required_else_help = true,
    disable_help_subcommand = false
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    Simulate(simulate::Opts),
    Fly(fly::Opts),
    Fit(fit::Opts),
    Diagnose(diagnose::Opts),
    Inertia(inertia::Opts),
    /// List the built-in parameter presets (one name a line)
    #[command(after_help = "Example:\n  quadlab presets")]
    Presets,
    /// Where the desktop window went: the page's own binary (top-level package)
    #[command(
        after_help = "The window:\n  cargo run --release --features desktop   (in quadlab's top folder)"
    )]
    App,
}

/// Why a command failed: the exit code and the message.
#[derive(Debug)]
pub enum Failure {
    /// The command line itself is wrong (exit 2).
    Usage(String),
    /// The input is bad or the work failed (exit 1).
    Input(Error),
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::Input(e)
    }
}

/// A usage error: an option's value is not what the option expects, or the
/// options do not go together.
pub fn usage(msg: impl Into<String>) -> Failure {
    Failure::Usage(msg.into())
}

/// What a command returns.
pub type Outcome = std::result::Result<(), Failure>;

// Value parsers: each error says what the option expects; clap's error
// carries it and `usage_message` prefixes the option's name
// ("option --dt: 'abc' is not a finite number").

/// A finite number.
pub fn finite(s: &str) -> std::result::Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("'{s}' is not a finite number"))
}

/// A finite number > 0.
pub fn positive(s: &str) -> std::result::Result<f64, String> {
    let x = finite(s)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("must be > 0, found {x}"))
    }
}

/// A rig name (`free`, `gimbal`, `hinge-x`, `hinge-y`).
pub fn rig(s: &str) -> std::result::Result<quadlab_core::Rig, String> {
    quadlab_core::Rig::parse(s).map_err(|e| e.to_string())
}

/// Read a whole file as text, decompressed when it is gzip (every command
/// reads every file through here: FORMATS §3.3); the error names it.
pub fn read_file(path: &str) -> quadlab_core::Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::msg(format!("{path}: cannot read: {e}")))?;
    quadlab_core::io::file_text(&bytes, path)
}

/// Write a whole file; the error names it.
pub fn write_file(path: &str, text: &str) -> quadlab_core::Result<()> {
    std::fs::write(path, text).map_err(|e| Error::msg(format!("{path}: cannot write: {e}")))
}

/// Parameters from a file, or a built-in preset by name when no such file
/// exists.
pub fn load_params(arg: &str) -> quadlab_core::Result<Params> {
    if std::path::Path::new(arg).exists() {
        Params::from_json_str(&read_file(arg)?, arg)
    } else if quadlab_core::model::presets::names().contains(&arg) {
        Params::preset(arg)
    } else {
        Err(Error::msg(format!(
            "{arg}: no such file, and no preset of that name (presets: {})",
            quadlab_core::model::presets::names().join(", ")
        )))
    }
}

/// Pretty JSON on stdout.
pub fn print_json(v: &serde_json::Value) -> quadlab_core::Result<()> {
    println!(
        "{}",
        serde_json::to_string_pretty(v).map_err(|e| Error::msg(e.to_string()))?
    );
    Ok(())
}

/// A reader that closes the pipe early (`quadlab help | head`) ends the
/// output, not the program with a panic: print! panics on a broken pipe, so
/// that one panic exits quietly; every other keeps the default report.
fn quiet_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

/// Values that start with `-` and a digit or a point (`--wind -1,0,0`,
/// `--moment -0.05`) are values, not options: clap would read `-1,0,0` as
/// short flags. Such a value is joined to its option (`--wind=-1,0,0`).
/// Anything else that starts with `-` stays an option, so an option that
/// takes a value never swallows a following `--flag`.
fn join_negative_values(args: &[String]) -> Vec<String> {
    let cli = Cli::command();
    let sub = args.first().and_then(|name| cli.find_subcommand(name));
    let takes_value = |long: &str| {
        sub.and_then(|s| s.get_arguments().find(|a| a.get_long() == Some(long)))
            .is_some_and(|a| a.get_action().takes_values())
    };
    let mut out = Vec::with_capacity(args.len());
    let mut i = 0;
    while i < args.len() {
        let a = &args[i];
        let next = args.get(i + 1);
        let negative = |v: &str| {
            v.strip_prefix('-')
                .and_then(|r| r.chars().next())
                .is_some_and(|c| c.is_ascii_digit() || c == '.')
        };
        match (a.strip_prefix("--"), next) {
            (Some(long), Some(v)) if !long.contains('=') && takes_value(long) && negative(v) => {
                out.push(format!("{a}={v}"));
                i += 2;
            }
            _ => {
                out.push(a.clone());
                i += 1;
            }
        }
    }
    out
}

/// The option's name in a clap context value (`--dt <S>` → `--dt`).
fn arg_name(v: Option<&ContextValue>) -> String {
    let s = match v {
        Some(ContextValue::String(s)) => s.clone(),
        Some(ContextValue::Strings(v)) => v.first().cloned().unwrap_or_default(),
        Some(other) => other.to_string(),
        None => String::new(),
    };
    s.split([' ', '=']).next().unwrap_or("").to_string()
}

/// quadlab's one-line message for a clap usage error of command `cmd`.
fn usage_message(e: &clap::Error, cmd: Option<&str>) -> String {
    let prefix = cmd.map(|c| format!("{c}: ")).unwrap_or_default();
    let arg = arg_name(e.get(ContextKind::InvalidArg));
    let value = match e.get(ContextKind::InvalidValue) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        _ => None,
    };
    let suggestion = |kind| match e.get(kind) {
        Some(ContextValue::String(s)) => format!(" (did you mean '{s}'?)"),
        Some(ContextValue::Strings(v)) if !v.is_empty() => {
            format!(" (did you mean '{}'?)", v.join("' or '"))
        }
        _ => String::new(),
    };
    match e.kind() {
        ErrorKind::InvalidSubcommand => {
            let name = match e.get(ContextKind::InvalidSubcommand) {
                Some(ContextValue::String(s)) => s.clone(),
                _ => String::new(),
            };
            format!(
                "unknown command '{name}'{}",
                suggestion(ContextKind::SuggestedSubcommand)
            )
        }
        ErrorKind::UnknownArgument if arg.starts_with('-') => format!(
            "{prefix}unknown option {arg}{}",
            suggestion(ContextKind::SuggestedArg)
        ),
        ErrorKind::UnknownArgument => format!("{prefix}unexpected argument '{arg}'"),
        ErrorKind::MissingRequiredArgument if arg.starts_with('-') => {
            format!("{prefix}missing required option {arg}")
        }
        ErrorKind::MissingRequiredArgument => format!("{prefix}missing {arg}"),
        ErrorKind::InvalidValue if value.as_deref() == Some("") => {
            format!("option {arg} needs a value")
        }
        ErrorKind::InvalidValue | ErrorKind::ValueValidation => {
            let why = std::error::Error::source(e)
                .map(|s| s.to_string())
                .unwrap_or_else(|| {
                    format!("'{}' is not a value it takes", value.unwrap_or_default())
                });
            format!("option {arg}: {why}")
        }
        ErrorKind::ArgumentConflict => {
            let prior = arg_name(e.get(ContextKind::PriorArg));
            if prior == arg || prior.is_empty() {
                format!("option {arg} given twice")
            } else {
                format!("{prefix}option {arg} cannot be used with {prior}")
            }
        }
        ErrorKind::TooManyValues | ErrorKind::NoEquals => format!(
            "option {arg} takes no value, found '{}'",
            value.unwrap_or_default()
        ),
        _ => {
            // Any other report: its first line, without clap's "error: ".
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("").trim();
            format!("{prefix}{}", first.strip_prefix("error: ").unwrap_or(first))
        }
    }
}

/// Run the CLI on `args` (without the program name); returns the exit code.
fn run(args: &[String]) -> i32 {
    quiet_broken_pipe();
    let args = join_negative_values(args);
    let cmd_name = args
        .first()
        .filter(|n| Cli::command().find_subcommand(n.as_str()).is_some())
        .cloned();
    let cli = match Cli::try_parse_from(std::iter::once("quadlab".to_string()).chain(args)) {
        Ok(c) => c,
        Err(e) => {
            return match e.kind() {
                // Help and version on stdout, exit 0; the usage of a bare
                // `quadlab` on stderr, exit 2: clap's own choices.
                ErrorKind::DisplayHelp
                | ErrorKind::DisplayVersion
                | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                    let _ = e.print();
                    e.exit_code()
                }
                _ => {
                    eprintln!("quadlab: {}", usage_message(&e, cmd_name.as_deref()));
                    match &cmd_name {
                        Some(c) => eprintln!("(quadlab {c} --help lists its options)"),
                        None => eprintln!("(quadlab help lists the commands)"),
                    }
                    2
                }
            };
        }
    };
    let result = match cli.cmd {
        Cmd::Simulate(o) => simulate::run(o),
        Cmd::Fly(o) => fly::run(o),
        Cmd::Fit(o) => fit::run(o),
        Cmd::Diagnose(o) => diagnose::run(o),
        Cmd::Inertia(o) => inertia::run(o),
        Cmd::App => Err(Failure::Input(Error::msg(DESKTOP))),
        Cmd::Presets => {
            for n in quadlab_core::model::presets::names() {
                println!("{n}");
            }
            Ok(())
        }
    };
    match result {
        Ok(()) => 0,
        Err(Failure::Usage(m)) => {
            eprintln!("quadlab: {m}");
            if let Some(c) = &cmd_name {
                eprintln!("(quadlab {c} --help lists its options)");
            }
            2
        }
        Err(Failure::Input(e)) => {
            eprintln!("quadlab: {e}");
            1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn a_negative_value_is_joined_to_its_option_and_a_flag_is_not() {
        let a = strings(&["fly", "--wind", "-1,0,0", "--out", "--json", "--moment"]);
        assert_eq!(
            join_negative_values(&a),
            strings(&["fly", "--wind=-1,0,0", "--out", "--json", "--moment"])
        );
        let f = strings(&["fit", "a.csv", "--moment", "-.05", "--json", "-2"]);
        assert_eq!(
            join_negative_values(&f),
            strings(&["fit", "a.csv", "--moment=-.05", "--json", "-2"])
        );
    }
}

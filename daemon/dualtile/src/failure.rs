//! How a command fails: a user's mistake (exit 2, `error: …`), an internal
//! fault (exit 1) or a part that fails its strength check (exit 3), so
//! scripts and the daemon can tell them apart.
use std::fmt::Display;
use std::process::ExitCode;

#[derive(Debug)]
pub enum Failure {
    /// Bad input: each line is printed as `error: <line>`.
    User(Vec<String>),
    /// Something broke that the user could not have prevented.
    Internal(anyhow::Error),
    /// Stopped by Ctrl-C (SIGINT) after cleaning up: exit 130, as a shell
    /// reports a command killed by SIGINT.
    Interrupted(String),
    /// The command did its work, wrote its files and printed its figures,
    /// but the part is weaker than required: exit 3, so a script never
    /// takes a part that FAILS for one that passes.
    StrengthFails(String),
}

impl Failure {
    pub fn user(message: impl Display) -> Self {
        Self::User(message.to_string().lines().map(str::to_owned).collect())
    }

    pub fn report(self) -> ExitCode {
        match self {
            Self::User(lines) => {
                for line in lines {
                    eprintln!("error: {line}");
                }
                ExitCode::from(2)
            }
            Self::Internal(error) => {
                eprintln!("internal error: {error:#}");
                ExitCode::from(1)
            }
            Self::Interrupted(message) => {
                eprintln!("interrupted: {message}");
                ExitCode::from(130)
            }
            Self::StrengthFails(message) => {
                eprintln!("FAILS: {message}");
                ExitCode::from(3)
            }
        }
    }
}

impl From<anyhow::Error> for Failure {
    fn from(error: anyhow::Error) -> Self {
        Self::Internal(error)
    }
}

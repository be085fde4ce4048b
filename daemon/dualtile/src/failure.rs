//! How a command fails: a user's mistake (exit 2, `error: …`) or an internal
//! fault (exit 1), so scripts and the daemon can tell the two apart.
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
        }
    }
}

impl From<anyhow::Error> for Failure {
    fn from(error: anyhow::Error) -> Self {
        Self::Internal(error)
    }
}

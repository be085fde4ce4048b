//! API keys. A key is 32 random bytes shown once, as hex, when the user is
//! made; the store keeps only its SHA-256. The key has full entropy, so a
//! fast hash is enough: there is no password to guess from it.
use rand::RngCore as _;
use serde::Serialize;
use sha2::{Digest as _, Sha256};

/// Every key starts with this, so a leaked one is easy to recognise in logs
/// and secret scanners.
pub const KEY_PREFIX: &str = "dtk_";

/// The name jobs get when nobody has to log in (a loopback daemon with no users).
pub const LOCAL_USER: &str = "local";

#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct User {
    pub name: String,
    pub admin: bool,
}

/// A freshly made key: give `secret` to the user, store `hash`.
#[derive(Debug)]
pub struct ApiKey {
    pub secret: String,
}

impl ApiKey {
    pub fn generate() -> Self {
        let mut bytes = [0u8; 32];
        rand::rng().fill_bytes(&mut bytes);
        Self { secret: format!("{KEY_PREFIX}{}", to_hex(&bytes)) }
    }
}

/// The stored form of a key.
pub fn hash_key(secret: &str) -> String {
    to_hex(&Sha256::digest(secret.as_bytes()))
}

pub(crate) fn to_hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    bytes.iter().fold(String::with_capacity(bytes.len() * 2), |mut hex, b| {
        let _ = write!(hex, "{b:02x}");
        hex
    })
}

/// User names: short, plain, usable in URLs and logs.
pub fn check_user_name(name: &str) -> Result<(), String> {
    let ok = !name.is_empty()
        && name.len() <= 32
        && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
        && name.starts_with(|c: char| c.is_ascii_alphanumeric());
    if ok {
        Ok(())
    } else {
        Err(format!("`{name}` is not a valid user name (letters, digits, `-`, `_`, `.`; at most 32)"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_distinct_and_hash_stably() {
        let a = ApiKey::generate();
        let b = ApiKey::generate();
        assert_ne!(a.secret, b.secret);
        assert_eq!(a.secret.len(), KEY_PREFIX.len() + 64);
        assert_eq!(hash_key(&a.secret), hash_key(&a.secret));
        assert_ne!(hash_key(&a.secret), hash_key(&b.secret));
        assert!(!hash_key(&a.secret).contains(&a.secret[KEY_PREFIX.len()..]));
    }
}

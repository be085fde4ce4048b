//! Dashboard sessions, users as the dashboard manages them, and each job's
//! state history.
//!
//! A signed-in browser holds a random session id in a cookie; the store
//! keeps only its SHA-256 (as for API keys), the user it belongs to, the
//! session's CSRF token and when it expires. Sessions live in the same
//! SQLite file as the queue, so a daemon restart (an upgrade, a crash) does
//! not sign everybody out, and revoking a user ends their sessions in the
//! same transaction.
use rand::RngCore as _;
use rusqlite::{OptionalExtension as _, params};
use serde::Serialize;

use crate::state::JobState;
use crate::store::{Store, StoreError, now_ms};
use crate::users::{LOCAL_USER, User, hash_key, to_hex};

/// A session just made: `secret` goes into the cookie (shown nowhere else),
/// `csrf` into every form of the session's pages.
#[derive(Debug, Clone)]
pub struct NewSession {
    pub secret: String,
    pub csrf: String,
    pub expires_ms: i64,
}

/// A live session.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Session {
    pub user: User,
    pub csrf: String,
    pub expires_ms: i64,
}

/// One step of a job's life, as recorded by [`Store::transition`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HistoryEntry {
    pub state: JobState,
    pub at_ms: i64,
    pub message: Option<String>,
}

fn random_hex() -> String {
    let mut bytes = [0u8; 32];
    rand::rng().fill_bytes(&mut bytes);
    to_hex(&bytes)
}

impl Store {
    /// Open a session for `user` lasting `ttl_ms`.
    pub fn create_session(&self, user: &str, ttl_ms: i64) -> Result<NewSession, StoreError> {
        let session = NewSession { secret: random_hex(), csrf: random_hex(), expires_ms: now_ms() + ttl_ms };
        let conn = self.conn();
        // Expired sessions are dropped whenever a new one is made: the table
        // stays as small as the number of people signed in.
        conn.execute("DELETE FROM sessions WHERE expires_ms <= ?1", [now_ms()])?;
        conn.execute(
            "INSERT INTO sessions (id_hash, user, csrf, expires_ms) VALUES (?1, ?2, ?3, ?4)",
            params![hash_key(&session.secret), user, session.csrf, session.expires_ms],
        )?;
        Ok(session)
    }

    /// The live session whose cookie holds `secret`, with its user as the
    /// users table has them now (a revoked user has no session).
    pub fn session(&self, secret: &str) -> Result<Option<Session>, StoreError> {
        Ok(self
            .conn()
            .query_row(
                // The local user of an open daemon (no users) exists only
                // while there are no users: adding the first one ends its sessions.
                "SELECT s.user, COALESCE(u.admin, 1), s.csrf, s.expires_ms
                 FROM sessions s LEFT JOIN users u ON u.name = s.user
                 WHERE s.id_hash = ?1 AND s.expires_ms > ?2
                   AND (u.name IS NOT NULL OR (s.user = ?3 AND NOT EXISTS (SELECT 1 FROM users)))",
                params![hash_key(secret), now_ms(), LOCAL_USER],
                |r| {
                    Ok(Session {
                        user: User { name: r.get(0)?, admin: r.get(1)? },
                        csrf: r.get(2)?,
                        expires_ms: r.get(3)?,
                    })
                },
            )
            .optional()?)
    }

    /// Sign out: the cookie's session stops working at once.
    pub fn end_session(&self, secret: &str) -> Result<(), StoreError> {
        self.conn().execute("DELETE FROM sessions WHERE id_hash = ?1", [hash_key(secret)])?;
        Ok(())
    }

    /// Every user, by name.
    pub fn users(&self) -> Result<Vec<User>, StoreError> {
        let conn = self.conn();
        let mut stmt = conn.prepare_cached("SELECT name, admin FROM users ORDER BY name")?;
        let rows = stmt.query_map([], |r| Ok(User { name: r.get(0)?, admin: r.get(1)? }))?;
        Ok(rows.collect::<Result<_, _>>()?)
    }

    /// Revoke a user: their key and every session of theirs stop working.
    /// Their jobs stay. False if there was no such user.
    pub fn remove_user(&self, name: &str) -> Result<bool, StoreError> {
        let mut conn = self.conn();
        let tx = conn.transaction()?;
        tx.execute("DELETE FROM sessions WHERE user = ?1", [name])?;
        let removed = tx.execute("DELETE FROM users WHERE name = ?1", [name])?;
        tx.commit()?;
        Ok(removed > 0)
    }

    /// The states job `id` went through, oldest first.
    pub fn history(&self, id: i64) -> Result<Vec<HistoryEntry>, StoreError> {
        let conn = self.conn();
        let mut stmt =
            conn.prepare_cached("SELECT state, at_ms, message FROM job_history WHERE job = ?1 ORDER BY rowid")?;
        let rows = stmt.query_map([id], |r| Ok((r.get::<_, String>(0)?, r.get(1)?, r.get(2)?)))?;
        let mut entries = Vec::new();
        for row in rows {
            let (state, at_ms, message) = row?;
            let state = state.parse().map_err(|message| StoreError::Corrupt { id, message })?;
            entries.push(HistoryEntry { state, at_ms, message });
        }
        Ok(entries)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::{Change, NewJob};

    #[test]
    fn a_session_works_until_it_is_ended_or_its_user_revoked() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open_shared(dir.path()).unwrap();
        store.add_user("ann", false).unwrap();
        store.add_user("root", true).unwrap();
        let a = store.create_session("ann", 60_000).unwrap();
        let b = store.create_session("ann", 60_000).unwrap();
        assert_ne!(a.secret, b.secret);
        assert_ne!(a.csrf, a.secret);
        let live = store.session(&a.secret).unwrap().unwrap();
        assert_eq!((live.user.name.as_str(), live.user.admin, live.csrf.as_str()), ("ann", false, a.csrf.as_str()));
        assert_eq!(store.session("not-a-session").unwrap(), None);
        store.end_session(&a.secret).unwrap();
        assert_eq!(store.session(&a.secret).unwrap(), None);
        assert!(store.session(&b.secret).unwrap().is_some());
        assert!(store.remove_user("ann").unwrap());
        assert_eq!(store.session(&b.secret).unwrap(), None);
        assert!(!store.remove_user("ann").unwrap());
        assert_eq!(store.users().unwrap(), [User { name: "root".into(), admin: true }]);
        let expired = store.create_session("root", -1).unwrap();
        assert_eq!(store.session(&expired.secret).unwrap(), None);
    }

    #[test]
    fn the_local_users_sessions_end_when_the_first_user_is_added() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open_shared(dir.path()).unwrap();
        let local = store.create_session(LOCAL_USER, 60_000).unwrap();
        let stranger = store.create_session("nobody", 60_000).unwrap();
        assert!(store.session(&local.secret).unwrap().unwrap().user.admin);
        assert_eq!(store.session(&stranger.secret).unwrap(), None);
        store.add_user("root", true).unwrap();
        assert_eq!(store.session(&local.secret).unwrap(), None);
    }

    #[test]
    fn sessions_survive_reopening_the_store() {
        let dir = tempfile::tempdir().unwrap();
        let secret = {
            let store = Store::open_shared(dir.path()).unwrap();
            store.add_user("ann", false).unwrap();
            store.create_session("ann", 60_000).unwrap().secret
        };
        let (store, _) = Store::open(dir.path()).unwrap();
        assert_eq!(store.session(&secret).unwrap().unwrap().user.name, "ann");
    }

    #[test]
    fn the_history_lists_every_transition_in_order() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open_shared(dir.path()).unwrap();
        let spec = crate::JobSpec::parse(r#"{"kind": "print", "name": "p", "gcode": "p.gcode"}"#).unwrap();
        let job = store.insert(&NewJob { spec, owner: "ann".into(), files: None, held: false }).unwrap();
        store.transition(job.id, JobState::Ready, Change::default()).unwrap();
        store.transition(job.id, JobState::Cancelled, Change::message("cancelled by ann")).unwrap();
        assert!(store.transition(job.id, JobState::Done, Change::default()).is_err());
        let history = store.history(job.id).unwrap();
        let states: Vec<_> = history.iter().map(|h| h.state).collect();
        assert_eq!(states, [JobState::Queued, JobState::Ready, JobState::Cancelled]);
        assert_eq!(history[2].message.as_deref(), Some("cancelled by ann"));
        assert!(history.windows(2).all(|w| w[0].at_ms <= w[1].at_ms));
    }
}

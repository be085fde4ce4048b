//! Keys, owners and admins; and the refusal to run open on a network.
mod common;

use common::{Daemon, gcode, options, sim, state};
use dualtile_api::ServeError;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn members_manage_their_own_jobs_and_admins_everything() {
    let mut keys = Vec::new();
    let daemon = Daemon::start_with(vec![sim("sim", 2)], common::fabrication(), |data| {
        let store = dualtile_queue::Store::open_shared(data).unwrap();
        for (name, admin) in [("root", true), ("ann", false), ("bob", false)] {
            keys.push(store.add_user(name, admin).unwrap().secret);
        }
    })
    .await;
    let [root, ann, bob] = [&keys[0], &keys[1], &keys[2]].map(|k| Some(k.as_str()));

    assert_eq!(daemon.get("/api/jobs", None).await.0, 401);
    assert_eq!(daemon.get("/api/jobs", Some("dtk_0000")).await.0, 401);
    assert_eq!(daemon.submit_print("x", &gcode(5), "", None).await.0, 401);

    let (status, job) = daemon.submit_print("anns", &gcode(3000), "", ann).await;
    assert_eq!(status, 201, "{job}");
    assert_eq!(job["owner"], "ann");
    let id = job["id"].as_i64().unwrap();
    daemon.wait_job(id, ann, |j| state(j) == "printing").await;

    // Bob sees the queue but not the details of Ann's job, and cannot touch it or her print.
    let (_, list) = daemon.get("/api/jobs", bob).await;
    assert_eq!(list["jobs"][0]["id"], id);
    assert_eq!(list["jobs"][0]["owner"], "ann");
    assert_eq!(list["jobs"][0]["name"], "");
    assert_eq!(daemon.get(&format!("/api/jobs/{id}"), bob).await.0, 403);
    assert_eq!(daemon.post(&format!("/api/jobs/{id}/cancel"), bob).await.0, 403);
    assert_eq!(daemon.post("/api/printers/sim/pause", bob).await.0, 403);
    assert_eq!(daemon.get(&format!("/api/jobs/{id}/artifacts/anns.gcode"), bob).await.0, 403);
    assert_eq!(daemon.post("/api/queue/pause", ann).await.0, 403);
    // Ann may pause her own print; the admin may cancel it.
    let (status, printer) = daemon.post("/api/printers/sim/pause", ann).await;
    assert_eq!(status, 200, "{printer}");
    let (_, job) = daemon.get(&format!("/api/jobs/{id}"), ann).await;
    assert_eq!(state(&job), "printing");
    let (status, job) = daemon.post(&format!("/api/jobs/{id}/cancel"), root).await;
    assert_eq!((status, state(&job)), (200, "cancelled"));
    // Filters.
    let (_, mine) = daemon.get("/api/jobs?owner=bob", root).await;
    assert_eq!(mine["jobs"].as_array().unwrap().len(), 0);
    let (status, body) = daemon.get("/api/jobs?state=paused", root).await;
    assert_eq!((status, body["field"].as_str()), (422, Some("state")));
    daemon.stop().await;
}

#[tokio::test]
async fn an_open_daemon_refuses_a_network_address() {
    let data = tempfile::tempdir().unwrap();
    let mut opts = options(data.path(), vec![sim("sim", 0)]);
    opts.listen = "0.0.0.0:0".parse().unwrap();
    let err = dualtile_api::start(opts, common::fabrication()).await.unwrap_err();
    assert!(matches!(err, ServeError::OpenNonLoopback(_)), "{err}");
    assert!(err.to_string().contains("users add"), "{err}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn users_from_the_config_file_get_in_with_their_keys_and_their_roles() {
    let (ann_key, root_key) = ("dtk_ann-secret-for-the-test", "dtk_root-secret-for-the-test");
    let text = format!(
        "[[users]]\nname = \"ann\"\nkey_sha256 = \"{}\"\n[[users]]\nname = \"root\"\nadmin = true\nkey_sha256 = \"{}\"\n",
        dualtile_queue::users::hash_key(ann_key),
        dualtile_queue::users::hash_key(root_key)
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dualtile.toml");
    std::fs::write(&path, &text).unwrap();
    let config = dualtile_api::Config::load(&path).unwrap();
    let data = tempfile::tempdir().unwrap();
    let mut opts = options(data.path(), vec![sim("sim", 0)]);
    opts.users = config.users;
    // With users configured, a network address is allowed.
    opts.listen = "0.0.0.0:0".parse().unwrap();
    let running = dualtile_api::start(opts, common::fabrication()).await.unwrap();
    let http = reqwest::Client::new();
    let url = format!("http://127.0.0.1:{}/api/queue/pause", running.addr.port());
    let as_user = |key: &str| http.post(&url).header("X-Api-Key", key).send();
    assert_eq!(as_user(ann_key).await.unwrap().status(), 403, "ann is a member");
    assert_eq!(as_user(root_key).await.unwrap().status(), 200, "root is an admin");
    assert_eq!(as_user("dtk_wrong").await.unwrap().status(), 401);
    running.shutdown().await;

    for (bad, field) in [
        (text.replace("name = \"ann\"", "name = \"root\""), "users[1].name"),
        (text.replace(&dualtile_queue::users::hash_key(ann_key), "abc"), "users[0].key_sha256"),
    ] {
        std::fs::write(&path, bad).unwrap();
        let err = dualtile_api::Config::load(&path).unwrap_err().to_string();
        assert!(err.contains(field), "{err}");
    }
}

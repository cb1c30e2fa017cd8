//! The Kubernetes manifests (`scripts/kubernetes/`), which no cluster here runs: they parse,
//! the render job is an Indexed Job whose completions are its `--shards`, its command line and
//! the merge's are ones `nlcsg` takes, and the merge reads the folder the shards are written
//! to, on the same volume.

use yaml_rust2::{Yaml, YamlLoader};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/kubernetes");

fn manifest(name: &str) -> Yaml {
    let text = std::fs::read_to_string(format!("{DIR}/{name}")).unwrap();
    let mut docs = YamlLoader::load_from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(docs.len(), 1, "{name}: one document");
    docs.remove(0)
}

fn text<'a>(y: &'a Yaml, what: &str) -> &'a str {
    y.as_str()
        .unwrap_or_else(|| panic!("{what} is not a string: {y:?}"))
}

/// The one container of a job: its command line and the volume claim mounted at its path.
fn container(job: &Yaml, name: &str) -> (Vec<String>, String, String) {
    assert_eq!(text(&job["apiVersion"], "apiVersion"), "batch/v1", "{name}");
    assert_eq!(text(&job["kind"], "kind"), "Job", "{name}");
    let pod = &job["spec"]["template"]["spec"];
    assert_eq!(
        text(&pod["restartPolicy"], "restartPolicy"),
        "Never",
        "{name}"
    );
    let containers = pod["containers"].as_vec().expect("containers");
    assert_eq!(containers.len(), 1, "{name}");
    let c = &containers[0];
    let command: Vec<String> = c["command"]
        .as_vec()
        .expect("a command")
        .iter()
        .map(|a| text(a, "an argument").to_string())
        .collect();
    let mounts = c["volumeMounts"].as_vec().expect("volume mounts");
    let volume = text(&mounts[0]["name"], "a mount's volume");
    let path = text(&mounts[0]["mountPath"], "a mount's path").to_string();
    let claim = pod["volumes"]
        .as_vec()
        .expect("volumes")
        .iter()
        .find(|v| v["name"].as_str() == Some(volume))
        .map(|v| text(&v["persistentVolumeClaim"]["claimName"], "a claim").to_string())
        .expect("the mounted volume is a claim");
    (command, path, claim)
}

#[test]
fn the_manifests_make_an_indexed_render_and_its_merge_on_one_volume() {
    let render = manifest("render-job.yaml");
    let merge = manifest("merge-job.yaml");
    let volume = manifest("volume.yaml");
    assert_eq!(
        text(&render["spec"]["completionMode"], "completionMode"),
        "Indexed"
    );
    let completions = render["spec"]["completions"].as_i64().expect("completions");
    let (command, render_path, render_claim) = container(&render, "render");
    assert_eq!(command[..2], ["nlcsg", "render"]);
    // nlcsg's own parser takes the command line, as one of `completions` shards.
    let (model, flags) = nlcsg::cli::parse_render(&command[2..]).unwrap();
    nlcsg::models::find(&model).expect("a built-in model");
    assert_eq!(flags.shard, Some(nlcsg::flags::ShardArg::Auto));
    assert_eq!(flags.shards, Some(completions as u32));
    let picture = flags.output.expect("-o");
    assert!(
        picture.starts_with(&render_path),
        "{picture:?} is not on the volume"
    );

    let (command, merge_path, merge_claim) = container(&merge, "merge");
    assert_eq!(command[..2], ["nlcsg", "merge"]);
    assert_eq!(merge_claim, render_claim);
    assert_eq!(merge_path, render_path);
    // `merge -o PICTURE FOLDER`: the render's picture, from the folder its shards are in.
    let o = command.iter().position(|a| a == "-o").expect("merge -o");
    assert_eq!(std::path::Path::new(&command[o + 1]), picture);
    let folder = command.last().unwrap();
    assert_eq!(Some(std::path::Path::new(folder)), picture.parent());

    assert_eq!(text(&volume["kind"], "kind"), "PersistentVolumeClaim");
    assert_eq!(text(&volume["metadata"]["name"], "name"), render_claim);
    let modes = volume["spec"]["accessModes"]
        .as_vec()
        .expect("access modes");
    assert!(
        modes.iter().any(|m| m.as_str() == Some("ReadWriteMany")),
        "every render pod writes to the volume at once"
    );
}

//! `nlcsg serve` over HTTP: the picture is `nlcsg render`'s, byte for byte; bad values,
//! oversize requests and foreign `Host` or `Origin` get a 4xx with a message.

use nlcsg::flags::RenderFlags;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};

/// One HTTP/1.1 GET with `headers`: the status, the headers' text and the body.
fn get(addr: SocketAddr, path: &str, headers: &[(&str, &str)]) -> (u16, String, Vec<u8>) {
    request(addr, "GET", path, headers, "")
}

/// One HTTP/1.1 request: the status, the headers' text and the body.
fn request(
    addr: SocketAddr,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: &str,
) -> (u16, String, Vec<u8>) {
    let mut s = TcpStream::connect(addr).unwrap();
    let mut req = format!(
        "{method} {path} HTTP/1.1\r\nConnection: close\r\nContent-Length: {}\r\n",
        body.len()
    );
    for (k, v) in headers {
        req += &format!("{k}: {v}\r\n");
    }
    req += "\r\n";
    req += body;
    s.write_all(req.as_bytes()).unwrap();
    let mut raw = vec![];
    s.read_to_end(&mut raw).unwrap();
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let head = String::from_utf8_lossy(&raw[..split]).into_owned();
    let status = head.split(' ').nth(1).unwrap().parse().unwrap();
    let mut body = raw[split + 4..].to_vec();
    if head
        .to_ascii_lowercase()
        .contains("transfer-encoding: chunked")
    {
        body = unchunk(&body);
    }
    (status, head, body)
}

fn unchunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = vec![];
    loop {
        let line = b.windows(2).position(|w| w == b"\r\n").unwrap();
        let n = usize::from_str_radix(std::str::from_utf8(&b[..line]).unwrap().trim(), 16).unwrap();
        if n == 0 {
            return out;
        }
        out.extend_from_slice(&b[line + 2..line + 2 + n]);
        b = &b[line + 2 + n + 2..];
    }
}

fn server() -> (SocketAddr, String) {
    serve("sierpinski")
}

fn serve(model: &str) -> (SocketAddr, String) {
    let addr = nlcsg::serve::spawn(
        model,
        None,
        &RenderFlags::default(),
        "127.0.0.1:0".parse().unwrap(),
    )
    .unwrap();
    (addr, format!("127.0.0.1:{}", addr.port()))
}

#[test]
fn a_render_is_the_same_png_as_nlcsg_render() {
    let (addr, host) = server();
    let (code, head, png) = get(
        addr,
        "/render.png?width=64&height=48&spp=2&p.depth=3&lod=0",
        &[("Host", &host)],
    );
    assert_eq!(code, 200, "{head}\n{}", String::from_utf8_lossy(&png));
    assert!(head.contains("image/png"));
    let dir = std::env::temp_dir().join(format!("nlcsg-serve-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("s.png");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_nlcsg"))
        .args([
            "render",
            "sierpinski",
            "--width",
            "64",
            "--height",
            "48",
            "--spp",
            "2",
        ])
        .args(["-D", "depth=3", "--lod", "0", "-o", out.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(status.success());
    let want = std::fs::read(&out).unwrap();
    assert!(png == want, "the served PNG differs from nlcsg render's");
    // And it is a picture, not a blank.
    let img = image::load_from_memory(&png).unwrap().to_rgb8();
    let colours: std::collections::BTreeSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(colours.len() > 50, "{} colours", colours.len());
    std::fs::remove_dir_all(&dir).ok();
    // The model's parameters, for the page's sliders.
    let (code, _, body) = get(addr, "/model", &[("Host", &host)]);
    assert_eq!(code, 200);
    let json = String::from_utf8(body).unwrap();
    assert!(json.contains("\"name\":\"depth\",\"value\":6"), "{json}");
    // The Sierpinski's recursion can end early: the page offers level of detail.
    assert!(json.contains("\"lod\":true"), "{json}");
    let (code, _, page) = get(
        addr,
        "/",
        &[("Host", &format!("localhost:{}", addr.port()))],
    );
    assert_eq!(code, 200);
    assert!(String::from_utf8_lossy(&page).contains("/render.png"));
}

#[test]
fn bad_and_oversize_requests_and_foreign_origins_are_refused_with_a_message() {
    let (addr, host) = server();
    let ask = |path: &str, extra: &[(&str, &str)]| {
        let mut h = vec![("Host", host.as_str())];
        h.extend_from_slice(extra);
        let (code, _, body) = get(addr, path, &h);
        (code, String::from_utf8_lossy(&body).into_owned())
    };
    for (path, code, needle) in [
        ("/render.png?p.depth=NaN", 400, "not a finite number"),
        ("/render.png?p.nope=1", 400, "nope"),
        ("/render.png?width=0", 400, "at least 1"),
        ("/render.png?width=100000", 413, "2048"),
        ("/render.png?spp=1000", 413, "64"),
        ("/render.png?lod=-1", 400, "level of detail"),
        ("/render.png?frobnicate=1", 400, "unknown field"),
        ("/render.png?epsilon=fast", 400, "positive number"),
    ] {
        let (c, body) = ask(path, &[]);
        assert_eq!(c, code, "{path}: {body}");
        assert!(body.contains(needle), "{path}: `{body}` lacks `{needle}`");
    }
    let (c, body) = ask(
        "/render.png?width=8&height=8",
        &[("Origin", "http://evil.example")],
    );
    assert_eq!(c, 403);
    assert!(body.contains("evil.example"), "{body}");
    let (c, _) = ask(
        "/render.png?width=8&height=8",
        &[("Origin", &format!("http://{host}"))],
    );
    assert_eq!(c, 200);
    // DNS rebinding: the right address under another name.
    let (c, _, body) = get(addr, "/model", &[("Host", "evil.example")]);
    assert_eq!(c, 403, "{}", String::from_utf8_lossy(&body));
    // A host named twice, or two ways (both were 200): refused, for every path.
    for path in ["/model", "/render.png?width=8&height=8", "/stats"] {
        let (c, _, body) = get(addr, path, &[("Host", &host), ("Host", "evil.example")]);
        let body = String::from_utf8_lossy(&body);
        assert_eq!(c, 400, "{path}: {body}");
        assert!(body.contains("more than one `Host`"), "{body}");
        let absolute = format!("http://evil.example{path}");
        let (c, _, body) = get(addr, &absolute, &[("Host", &host)]);
        let body = String::from_utf8_lossy(&body);
        assert_eq!(c, 400, "{absolute}: {body}");
        assert!(body.contains("evil.example"), "{body}");
    }
    // The request line may name this server itself.
    let (c, _, _) = get(addr, &format!("http://{host}/model"), &[("Host", &host)]);
    assert_eq!(c, 200);
}

#[test]
fn a_newer_request_stops_the_render_it_supersedes() {
    let (addr, host) = server();
    let h = host.clone();
    // A render of minutes (Figure 7 at depth 6, 2048 × 2048, 64 samples, unoptimized)...
    let slow = std::thread::spawn(move || {
        get(
            addr,
            "/render.png?width=2048&height=2048&spp=64&p.taper=0.5&supersede=1",
            &[("Host", &h)],
        )
    });
    std::thread::sleep(std::time::Duration::from_millis(500));
    // ...superseded by a small one, which is served.
    let (code, _, _) = get(
        addr,
        "/render.png?width=16&height=12&spp=1&supersede=1",
        &[("Host", &host)],
    );
    assert_eq!(code, 200);
    let (code, _, body) = slow.join().unwrap();
    assert_eq!(code, 409, "{}", String::from_utf8_lossy(&body));
    assert!(String::from_utf8_lossy(&body).contains("superseded"));
    let (_, _, stats) = get(addr, "/stats", &[("Host", &host)]);
    let stats = String::from_utf8(stats).unwrap();
    assert!(stats.contains("\"cancelled\":1"), "{stats}");
    assert!(stats.contains("\"renders\":2"), "{stats}");
}

/// The value of header `name` in a response's headers' text.
fn header<'a>(head: &'a str, name: &str) -> Option<&'a str> {
    head.lines().find_map(|l| {
        let (k, v) = l.split_once(':')?;
        k.eq_ignore_ascii_case(name).then(|| v.trim())
    })
}

#[test]
fn the_command_line_it_gives_makes_the_same_picture() {
    let (addr, host) = server();
    let (code, head, png) = get(
        addr,
        "/render.png?width=48&height=36&spp=1&p.depth=2&orbit=30,15&zoom=0.8&pan=0.05,-0.02&aov=normal",
        &[("Host", &host)],
    );
    assert_eq!(code, 200, "{}", String::from_utf8_lossy(&png));
    let command = header(&head, "x-nlcsg-command").expect("the command line");
    assert!(
        command.contains("--camera") && command.contains("--aov normal"),
        "{command}"
    );
    let stats = header(&head, "x-nlcsg-stats").expect("the render's figures");
    assert!(
        stats.contains("\"rays\":") && stats.contains("\"mode\":\"compiled\""),
        "{stats}"
    );
    let out = std::env::temp_dir().join(format!("nlcsg-serve-cmd-{}.png", std::process::id()));
    let args: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(&args[..2], ["nlcsg", "render"]);
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_nlcsg"))
        .args(&args[1..])
        .args(["-o", out.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(status.success(), "{command}");
    assert!(
        std::fs::read(&out).unwrap() == png,
        "`{command}` makes another picture"
    );
    std::fs::remove_file(&out).ok();
    // A download says it is one, with a file name.
    let (_, head, _) = get(
        addr,
        "/render.png?width=8&height=6&spp=1&download=1",
        &[("Host", &host)],
    );
    let disposition = header(&head, "content-disposition").unwrap_or("");
    assert!(
        disposition.starts_with("attachment") && disposition.contains("sierpinski-8x6.png"),
        "{head}"
    );
}

#[test]
fn a_model_file_is_checked_as_edited_and_written_only_when_saved() {
    let dir = std::env::temp_dir().join(format!("nlcsg-serve-edit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("column.nlcsg");
    let original = "pub system Column {\n    param height = 2;\n    root c;\n    node c = box(-0.3, 0, -0.3, 0.3, height, 0.3);\n}\n";
    std::fs::write(&file, original).unwrap();
    let (addr, host) = serve(file.to_str().unwrap());
    let h = [("Host", host.as_str())];
    let (code, _, text) = get(addr, "/source", &h);
    assert_eq!(
        (code, String::from_utf8(text).unwrap().as_str()),
        (200, original)
    );
    let picture = |q: &str| {
        let (code, _, png) = get(
            addr,
            &format!("/render.png?width=32&height=24&spp=1{q}"),
            &h,
        );
        assert_eq!(code, 200, "{}", String::from_utf8_lossy(&png));
        png
    };
    let before = picture("");
    // A mistake: 422, at its line and column, with the report the command line prints.
    let broken = original.replace("box(", "bx(");
    let (code, _, body) = request(addr, "POST", "/source", &h, &broken);
    let body = String::from_utf8(body).unwrap();
    assert_eq!(code, 422, "{body}");
    assert!(body.contains("\"line\":4,\"column\":14"), "{body}");
    assert!(body.contains("unknown primitive `bx`"), "{body}");
    assert!(body.contains("column.nlcsg:4:14"), "{body}");
    // The picture is still the last text without mistakes; the file is untouched.
    assert!(picture("") == before);
    // Well formed but not buildable (a recursion that never ends): a mistake at the node
    // where it is found, as `nlcsg check` reports it.
    let endless = original.replace(
        "node c = box(",
        "node c = if height > 0 { c } else { d };\n    node d = box(",
    );
    let (code, _, body) = request(addr, "POST", "/source", &h, &endless);
    let body = String::from_utf8(body).unwrap();
    assert_eq!(code, 422, "{body}");
    assert!(
        body.contains("\"line\":4,\"column\":10")
            && body.contains("cannot be built")
            && body.contains("recurses forever")
            && body.contains("column.nlcsg:4:10"),
        "{body}"
    );
    assert!(picture("") == before);
    // A new text without mistakes is the model from then on: its new parameter is shown, and
    // the picture changes; still nothing written.
    let taller = original
        .replace(
            "param height = 2;",
            "param height = 3;\n    param width = 0.5;",
        )
        .replace("-0.3, 0, -0.3, 0.3", "-width, 0, -width, width")
        .replace("height, 0.3", "height, width");
    let (code, _, body) = request(addr, "POST", "/source", &h, &taller);
    let body = String::from_utf8(body).unwrap();
    assert_eq!(code, 200, "{body}");
    assert!(body.contains("\"name\":\"width\",\"value\":0.5"), "{body}");
    // A column does not recurse: no level of detail to offer.
    assert!(body.contains("\"lod\":false"), "{body}");
    let after = picture("&p.width=0.4");
    assert!(after != before, "the edited model is rendered");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), original);
    // Saving is asked for, and writes that one file; a foreign page cannot.
    let (code, _, body) = request(
        addr,
        "POST",
        "/save",
        &[("Host", host.as_str()), ("Origin", "http://evil.example")],
        "x",
    );
    assert_eq!(code, 403, "{}", String::from_utf8_lossy(&body));
    let (code, _, body) = request(addr, "POST", "/save", &h, &taller);
    assert_eq!(code, 200, "{}", String::from_utf8_lossy(&body));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), taller);
    // A text may use another file beside the served one; a mistake there is said with its
    // file, line and column.
    std::fs::write(
        dir.join("ring.nlcsg"),
        "pub system Ring {\n    root r;\n    node r = torus(1, w);\n}\n",
    )
    .unwrap();
    let using = format!("use \"ring.nlcsg\";\n{original}");
    let (code, _, body) = request(addr, "POST", "/source", &h, &using);
    let body = String::from_utf8(body).unwrap();
    assert_eq!(code, 422, "{body}");
    assert!(
        body.contains("ring.nlcsg:3:23") && body.contains("\"line\":0"),
        "{body}"
    );
    std::fs::write(
        dir.join("ring.nlcsg"),
        "pub system Ring {\n    root r;\n    node r = torus(1, 0.2);\n}\n",
    )
    .unwrap();
    let (code, _, body) = request(
        addr,
        "POST",
        "/source",
        &h,
        &using.replace("root c;", "root d;\n    node d = union { c, Ring() };"),
    );
    assert_eq!(code, 200, "{}", String::from_utf8_lossy(&body));
    // A text past the limit is refused.
    let huge = "/".repeat(nlcsg::serve::MAX_SOURCE_BYTES + 1);
    let (code, _, _) = request(addr, "POST", "/source", &h, &huge);
    assert_eq!(code, 413);
    let (_, _, stats) = get(addr, "/stats", &h);
    let stats = String::from_utf8(stats).unwrap();
    assert!(
        stats.contains("\"edits\":2") && stats.contains("\"saves\":1"),
        "{stats}"
    );
    std::fs::remove_dir_all(&dir).ok();
    // A built-in model has no file to read or write.
    let (addr, host) = server();
    for (method, path) in [("GET", "/source"), ("POST", "/source"), ("POST", "/save")] {
        let (code, _, body) = request(addr, method, path, &[("Host", &host)], "x");
        assert_eq!(code, 404, "{method} {path}");
        assert!(String::from_utf8_lossy(&body).contains("built-in"));
    }
}

#[test]
fn progress_is_pushed_as_server_sent_events() {
    let (addr, host) = server();
    let h = host.clone();
    let render = std::thread::spawn(move || {
        get(
            addr,
            "/render.png?width=256&height=192&spp=4&supersede=1",
            &[("Host", &h)],
        )
    });
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(std::time::Duration::from_secs(60)))
        .unwrap();
    write!(s, "GET /progress HTTP/1.1\r\nHost: {host}\r\n\r\n").unwrap();
    let mut seen = String::new();
    let mut buf = [0u8; 4096];
    // Until the render is done: an event whose done equals its total (> 0).
    while !seen.lines().any(|l| {
        l.strip_prefix("data: ").is_some_and(|d| {
            let n: Vec<u64> = d
                .split(|c: char| !c.is_ascii_digit())
                .filter_map(|x| x.parse().ok())
                .collect();
            n.len() == 2 && n[0] == n[1] && n[1] > 0
        })
    }) {
        let n = s
            .read(&mut buf)
            .expect("progress events until the render is done");
        assert!(n > 0, "the stream ended: {seen}");
        seen += &String::from_utf8_lossy(&buf[..n]);
    }
    assert!(
        seen.to_ascii_lowercase().contains("text/event-stream"),
        "{seen}"
    );
    assert_eq!(render.join().unwrap().0, 200);
}

/// Texts that broke the preview (issue 28): a path of 10 800 nodes was taken (200), and the next
/// picture overflowed the bounds walk's stack and aborted the server; two 250 KB literals,
/// checked on the server's own threads in time that grows with the square of their length,
/// left every endpoint unanswered for 40 s. Both are refused now, each with its reason, and
/// the server goes on answering with the last good model.
#[test]
fn texts_that_broke_the_preview_are_refused_and_it_goes_on() {
    let dir = std::env::temp_dir().join(format!("nlcsg-serve-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("ball.nlcsg");
    std::fs::write(&file, "pub system Ball { root b; node b = sphere(1); }\n").unwrap();
    let (addr, host) = serve(file.to_str().unwrap());
    let h = [("Host", host.as_str())];
    let picture = || get(addr, "/render.png?width=16&height=12&spp=1", &h).0;
    assert_eq!(picture(), 200);
    // 120 nodes, each a chain of 90 inline C-nodes to the next.
    let mut deep = String::from("pub system Deep {\n    param d = 0;\n    root n0;\n");
    for i in 0..120 {
        deep += &format!(
            "    node n{i} = {}n{};\n",
            "calc { d = 1 } -> ".repeat(90),
            i + 1
        );
    }
    deep += "    node n120 = sphere(1);\n}\n";
    assert!(deep.len() < nlcsg::serve::MAX_SOURCE_BYTES);
    let (code, _, body) = request(addr, "POST", "/source", &h, &deep);
    let body = String::from_utf8(body).unwrap();
    assert_eq!(code, 422, "{body}");
    assert!(body.contains("more than 8192 nodes"), "{body}");
    assert_eq!(picture(), 200, "the server is gone");
    // Two long literals at once: each refused at its place, and the server answers the while.
    let literal = format!(
        "pub system Long {{ root a; node a = sphere({}); }}\n",
        "1".repeat(250_000)
    );
    let posts: Vec<_> = (0..2)
        .map(|_| {
            let (literal, host) = (literal.clone(), host.clone());
            std::thread::spawn(move || {
                request(addr, "POST", "/source", &[("Host", &host)], &literal)
            })
        })
        .collect();
    let (code, _, _) = get(addr, "/stats", &h);
    assert_eq!(code, 200);
    for p in posts {
        let (code, _, body) = p.join().unwrap();
        let body = String::from_utf8(body).unwrap();
        // 429 where the other took the last check's slot.
        assert!(code == 422 || code == 429, "{code}: {body}");
        if code == 422 {
            assert!(body.contains("250000 characters long"), "{body}");
            assert!(body.contains("\"line\":1,\"column\":43"), "{body}");
        }
    }
    assert_eq!(picture(), 200);
    std::fs::remove_dir_all(&dir).ok();
}

/// The numbers `/stats` gives, by name.
fn stats_of(addr: SocketAddr, host: &str) -> std::collections::HashMap<String, u64> {
    let (_, _, body) = get(addr, "/stats", &[("Host", host)]);
    let body = String::from_utf8(body).unwrap();
    body.trim_matches(|c| c == '{' || c == '}')
        .split(',')
        .filter_map(|kv| {
            let (k, v) = kv.split_once(':')?;
            Some((k.trim_matches('"').to_string(), v.parse().ok()?))
        })
        .collect()
}

/// Ten clients that asked for a picture of minutes and hung up after 0.3 s left ten renders
/// running, none cancelled, and new ones were still let in: a hung-up client's handler was
/// dropped, and its slot with it, while its render went on. Now a render is stopped when its
/// client goes away, and holds its slot until it has stopped.
#[test]
fn a_client_that_hangs_up_stops_its_render() {
    let (addr, host) = server();
    let ask = format!(
        "GET /render.png?width=2048&height=2048&spp=64&p.taper=0.4 HTTP/1.1\r\nHost: {host}\r\n\r\n"
    );
    let clients: Vec<TcpStream> = (0..10)
        .map(|_| {
            let mut s = TcpStream::connect(addr).unwrap();
            s.write_all(ask.as_bytes()).unwrap();
            s
        })
        .collect();
    std::thread::sleep(std::time::Duration::from_millis(300));
    drop(clients);
    // Until every render that was let in has stopped (a render of minutes unless stopped).
    let started = std::time::Instant::now();
    let stats = loop {
        let s = stats_of(addr, &host);
        assert!(s["running"] <= 2, "{s:?}");
        if s["running"] == 0 {
            break s;
        }
        assert!(
            started.elapsed() < std::time::Duration::from_secs(120),
            "renders still running: {s:?}"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    assert!(stats["renders"] >= 1 && stats["renders"] <= 2, "{stats:?}");
    assert_eq!(stats["cancelled"], stats["renders"], "{stats:?}");
    // And the slots are free again.
    let (code, _, _) = get(
        addr,
        "/render.png?width=8&height=6&spp=1",
        &[("Host", &host)],
    );
    assert_eq!(code, 200);
}

/// A picture of the model already built for its parameter values and options — another size,
/// camera, sample count or ε, or the same one again — builds nothing, and is the same PNG as
/// `nlcsg render` makes; a parameter changed builds its model once, and changed back, none.
#[test]
fn pictures_of_a_model_already_built_build_nothing_and_are_the_same() {
    let (addr, host) = server();
    let h = [("Host", host.as_str())];
    let png = |q: &str| {
        let (code, _, body) = get(addr, &format!("/render.png?{q}"), &h);
        assert_eq!(code, 200, "{q}: {}", String::from_utf8_lossy(&body));
        body
    };
    let builds = || stats_of(addr, &host)["builds"];
    let first = png("width=16&height=12&spp=1");
    assert_eq!(builds(), 1);
    png("width=24&height=18&spp=2&orbit=20,5");
    assert_eq!(png("width=16&height=12&spp=1"), first);
    assert_eq!(
        builds(),
        1,
        "another size, camera and sample count: no build"
    );
    png("width=16&height=12&spp=1&p.taper=0.3");
    assert_eq!(builds(), 2);
    assert_eq!(png("width=16&height=12&spp=1"), first);
    let tapered = png("width=16&height=12&spp=1&p.taper=0.3");
    assert_eq!(builds(), 2, "both kept");
    // How curved rays are refined is the render's: another ε or strategy builds nothing, and
    // is the picture `nlcsg render` makes with it.
    let coarse = png("width=16&height=12&spp=1&p.taper=0.3&epsilon=0.05");
    png("width=16&height=12&spp=1&p.taper=0.3&refine=up-front");
    assert_eq!(builds(), 2, "another ε or refinement: no build");
    assert!(coarse != tapered, "ε = 0.05 makes another picture");
    let out = std::env::temp_dir().join(format!("nlcsg-serve-eps-{}.png", std::process::id()));
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_nlcsg"))
        .args([
            "render",
            "sierpinski",
            "--width",
            "16",
            "--height",
            "12",
            "--spp",
            "1",
        ])
        .args([
            "-D",
            "taper=0.3",
            "--epsilon",
            "0.05",
            "-o",
            out.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(status.success());
    assert!(
        std::fs::read(&out).unwrap() == coarse,
        "a kept model at another ε differs from nlcsg render's"
    );
    std::fs::remove_file(&out).ok();
    // Two renders at once of the one kept model, at two ε: each its own picture (the setting
    // is each render's, not the shared model's).
    let ask = |q: &'static str| {
        let host = host.clone();
        std::thread::spawn(move || get(addr, &format!("/render.png?{q}"), &[("Host", &host)]))
    };
    let a = ask("width=16&height=12&spp=1&p.taper=0.3&epsilon=0.05");
    let b = ask("width=16&height=12&spp=1&p.taper=0.3");
    let (a, b) = (a.join().unwrap(), b.join().unwrap());
    assert_eq!((a.0, b.0), (200, 200));
    assert!(a.2 == coarse && b.2 == tapered, "two ε at once mixed up");
    assert_eq!(builds(), 2);
}

/// Two requests at once for a model not built yet both get the picture, the same bytes; and
/// however many values a client asks, the server keeps no more than its few last models (the
/// oldest is built again when asked once more).
#[test]
fn models_kept_are_few_and_two_requests_at_once_agree() {
    let (addr, host) = server();
    let ask = |q: String| {
        let host = host.clone();
        std::thread::spawn(move || get(addr, &format!("/render.png?{q}"), &[("Host", &host)]))
    };
    let q = "width=16&height=12&spp=1&p.taper=0.2".to_string();
    let (a, b) = (ask(q.clone()), ask(q));
    let (a, b) = (a.join().unwrap(), b.join().unwrap());
    assert_eq!((a.0, b.0), (200, 200));
    assert_eq!(a.2, b.2, "the same picture, built once or twice");
    let builds = || stats_of(addr, &host)["builds"];
    let at_once = builds();
    assert!((1..=2).contains(&at_once), "{at_once}");
    for k in 0..8 {
        let (code, _, _) = ask(format!("width=16&height=12&spp=1&p.taper=0.{}", k + 3))
            .join()
            .unwrap();
        assert_eq!(code, 200);
    }
    assert_eq!(builds(), at_once + 8);
    // taper=0.2 was asked 8 models ago: no longer kept.
    let (code, _, again) = ask("width=16&height=12&spp=1&p.taper=0.2".into())
        .join()
        .unwrap();
    assert_eq!(code, 200);
    assert_eq!(again, a.2);
    assert_eq!(builds(), at_once + 9);
}

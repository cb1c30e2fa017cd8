//! `nlcsg serve` over HTTP: the picture is `nlcsg render`'s, byte for byte; bad values,
//! oversize requests and foreign `Host` or `Origin` get a 4xx with a message.

use nlcsg::flags::RenderFlags;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};

/// One HTTP/1.1 GET with `headers`: the status, the headers' text and the body.
fn get(addr: SocketAddr, path: &str, headers: &[(&str, &str)]) -> (u16, String, Vec<u8>) {
    let mut s = TcpStream::connect(addr).unwrap();
    let mut req = format!("GET {path} HTTP/1.1\r\nConnection: close\r\n");
    for (k, v) in headers {
        req += &format!("{k}: {v}\r\n");
    }
    req += "\r\n";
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
    let addr = nlcsg::serve::spawn(
        "sierpinski",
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

//! `nlcsg serve`: a page on 127.0.0.1 that shows a model's picture and keeps it live as its
//! parameters, the camera or (for a model file) its text change.
//!
//! - `GET /render.png?…` the picture ([`request`] says the fields), the same bytes as
//!   `nlcsg render` with the same settings; its `x-nlcsg-stats` header carries `--stats`'s
//!   figures and `x-nlcsg-command` the `nlcsg render` command that makes the same picture.
//! - `GET /model` the model's name, parameters (with slider ranges) and whether it is a file.
//! - `GET /source`, `POST /source` a model file's text, and a new text checked by the
//!   language crate and, when it has no mistakes, interpreted from then on (nothing is
//!   compiled); its mistakes come back at their line and column. `POST /save` writes a text
//!   to that one file, and nowhere else: nothing in a request names a path.
//! - `GET /progress` server-sent events: tiles done of the newest render.
//! - `GET /stats` renders started, superseded, edits and saves.
//!
//! Requests whose `Host` or `Origin` is not the server's own are refused (DNS rebinding); image
//! size, samples, text size and renders in flight are bounded, each refusal a 4xx with a
//! message. Renders run on rayon's threads (through `spawn_blocking`), never on the server's.

mod json;
pub mod request;

use crate::flags::RenderFlags;
use crate::model_file;
use crate::target::{film_for, render_live, target, Live, Rendered, Target};
use axum::extract::{DefaultBodyLimit, RawQuery, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use nlcsg_runtime::error::{Error, Result};
use nlcsg_runtime::graph::Graph;
use nlcsg_runtime::render::Progress;
use request::{PictureRequest, Refusal};
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, RwLock};

pub use request::{MAX_SIDE, MAX_SPP};
/// Renders at once; more are refused (429) rather than queued.
pub const MAX_IN_FLIGHT: usize = 2;
/// The longest model text a request may send.
pub const MAX_SOURCE_BYTES: usize = 256 * 1024;

/// The model as it stands: built in, or a model file's last text without mistakes.
struct Current {
    target: Target,
    /// A model file's text (the one the target was made from).
    source: Option<String>,
}

struct Server {
    /// The model as the command line named it (a built-in's name or a file's path).
    model_arg: String,
    system: Option<String>,
    /// The one file requests may write: the model file, if it is one.
    file: Option<PathBuf>,
    current: RwLock<Arc<Current>>,
    base: RenderFlags,
    /// The `Host` values this server answers to.
    hosts: Vec<String>,
    in_flight: tokio::sync::Semaphore,
    /// The newest render that asked to supersede older ones (`supersede=1`, what the page
    /// sends): a newer one stops it.
    newest: Mutex<Option<Live>>,
    renders: AtomicU64,
    cancelled: AtomicU64,
    edits: AtomicU64,
    saves: AtomicU64,
}

impl Server {
    fn current(&self) -> Arc<Current> {
        self.current
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }
}

/// Refuses a request whose `Host` is not this server's, or whose `Origin` (sent by browsers
/// on cross-site requests) is another site's.
fn check_origin(s: &Server, headers: &HeaderMap) -> std::result::Result<(), Refusal> {
    let host = headers
        .get(header::HOST)
        .and_then(|h| h.to_str().ok())
        .unwrap_or("");
    if !s.hosts.iter().any(|h| h == host) {
        return Err((
            StatusCode::FORBIDDEN,
            format!("Host `{host}` is not this server (DNS rebinding is refused)"),
        ));
    }
    if let Some(origin) = headers.get(header::ORIGIN) {
        let origin = origin.to_str().unwrap_or("");
        if !s.hosts.iter().any(|h| origin == format!("http://{h}")) {
            return Err((
                StatusCode::FORBIDDEN,
                format!(
                    "requests from `{origin}` are refused: only this server's own page may ask"
                ),
            ));
        }
    }
    Ok(())
}

fn refused((code, message): Refusal) -> Response {
    (
        code,
        [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
        message,
    )
        .into_response()
}

fn json(code: StatusCode, body: String) -> Response {
    (code, [(header::CONTENT_TYPE, "application/json")], body).into_response()
}

async fn render_png(
    State(s): State<Arc<Server>>,
    headers: HeaderMap,
    RawQuery(query): RawQuery,
) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    let req = match PictureRequest::parse(&s.base, query.as_deref().unwrap_or("")) {
        Ok(r) => r,
        Err(r) => return refused(r),
    };
    let Ok(permit) = s.in_flight.try_acquire() else {
        return refused((
            StatusCode::TOO_MANY_REQUESTS,
            format!("{MAX_IN_FLIGHT} renders are already running; try again"),
        ));
    };
    let live = Live {
        orbit: req.orbit,
        ..Live::default()
    };
    if req.supersede {
        let mut newest = s.newest.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(old) = newest.replace(live.clone()) {
            old.cancel.cancel();
        }
    }
    s.renders.fetch_add(1, Ordering::Relaxed);
    let current = s.current();
    let flags = req.flags.clone();
    let done = tokio::task::spawn_blocking(move || {
        render_live(&current.target, &flags, &live).and_then(|mut r| {
            film_for(&mut r.out.film, &flags, true);
            let png = r
                .out
                .film
                .png_bytes()
                .map_err(|e| Error::Render(format!("cannot encode the picture: {e}")))?;
            Ok((png, r, current))
        })
    })
    .await;
    drop(permit);
    match done {
        Ok(Ok((png, rendered, current))) => {
            let mut response = ([(header::CONTENT_TYPE, "image/png")], png).into_response();
            let h = response.headers_mut();
            let stats = stats_json(&rendered);
            let command = command_line(&s, &req, &rendered);
            for (name, value) in [("x-nlcsg-stats", stats), ("x-nlcsg-command", command)] {
                if let Ok(v) = HeaderValue::from_str(&value) {
                    h.insert(name, v);
                }
            }
            h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
            if req.download {
                let w = rendered.out.film.width;
                let ht = rendered.out.film.height;
                let file = format!("{}-{w}x{ht}.png", current.target.name).replace(
                    |c: char| !c.is_ascii_alphanumeric() && c != '-' && c != '.',
                    "_",
                );
                if let Ok(v) = HeaderValue::from_str(&format!("attachment; filename=\"{file}\"")) {
                    h.insert(header::CONTENT_DISPOSITION, v);
                }
            }
            response
        }
        Ok(Err(Error::Cancelled)) => {
            s.cancelled.fetch_add(1, Ordering::Relaxed);
            refused((
                StatusCode::CONFLICT,
                "superseded by a newer request: this render was stopped".into(),
            ))
        }
        Ok(Err(e)) => refused((StatusCode::BAD_REQUEST, e.to_string())),
        Err(e) => refused((
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("the render failed: {e}"),
        )),
    }
}

/// `--stats`'s figures of one render, as JSON.
fn stats_json(r: &Rendered) -> String {
    let s = &r.out.stats;
    let t = &s.traversal;
    let rays = t.rays.max(1) as f64;
    let lines = s.refine.polylines;
    json::object(&[
        ("seconds", json::number(s.elapsed.as_secs_f64())),
        ("rays", t.rays.to_string()),
        ("box_tests_per_ray", json::number(t.box_tests as f64 / rays)),
        (
            "node_visits_per_ray",
            json::number(t.node_visits as f64 / rays),
        ),
        ("model_bytes", s.memory.total_bytes().to_string()),
        ("cache_entries", s.memory.cache_entries.to_string()),
        ("curved_rays", lines.to_string()),
        (
            "points_per_curved_ray",
            json::number(s.refine.points as f64 / lines.max(1) as f64),
        ),
        ("capped", s.refine.capped.to_string()),
        ("lod_cuts", t.lod_cuts.to_string()),
        (
            "mode",
            json::string(if r.interpreted {
                "interpreted"
            } else {
                "compiled"
            }),
        ),
    ])
}

/// The `nlcsg render` command that makes the picture of `req`, byte for byte.
fn command_line(s: &Server, req: &PictureRequest, r: &Rendered) -> String {
    let f = &req.flags;
    let quote = |a: &str| {
        if a.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./,=+".contains(c))
        {
            a.to_string()
        } else {
            format!("'{}'", a.replace('\'', r"'\''"))
        }
    };
    let film = &r.out.film;
    let mut c = format!("nlcsg render {}", quote(&s.model_arg));
    if let Some(sys) = &s.system {
        c += &format!(" --system {}", quote(sys));
    }
    c += &format!(" --width {} --height {}", film.width, film.height);
    if let Some(spp) = f.spp {
        c += &format!(" --spp {spp}");
    }
    for (k, v) in &f.defines {
        c += &format!(" -D {}={v}", quote(k));
    }
    if req.orbit != Live::default().orbit {
        let cam = &r.camera;
        let v = |p: nlcsg_runtime::glam::DVec3| format!("{},{},{}", p.x, p.y, p.z);
        c += &format!(
            " --camera {} --look-at {}",
            quote(&v(cam.position)),
            quote(&v(cam.look_at))
        );
    }
    if let Some(fov) = f.fov {
        c += &format!(" --fov {fov}");
    }
    if let Some(px) = f.lod.filter(|&px| px > 0.0) {
        c += &format!(" --lod {px}");
    }
    if let Some(e) = f.epsilon {
        c += &format!(" --epsilon {}", crate::flags::epsilon_text(e));
    }
    if let Some(refine) = f.refine {
        c += match refine {
            crate::flags::RefineArg::Lazy => " --refine lazy",
            crate::flags::RefineArg::UpFront => " --refine up-front",
        };
    }
    if let Some(aov) = f.aov {
        c += &format!(" --aov {}", aov.name());
    }
    for (flag, value) in [
        ("--seed", f.seed.map(|x| x.to_string())),
        ("--bounces", f.bounces.map(|x| x.to_string())),
        ("--bounds-cap", f.bounds_cap.map(|x| x.to_string())),
    ] {
        if let Some(v) = value {
            c += &format!(" {flag} {v}");
        }
    }
    if f.interpret {
        c += " --interpret";
    }
    c
}

/// A slider for parameter `p`: its range where the model gives one (`in lo..hi`), by 1 where
/// the range and the default are whole and the range wider than 1, else in a hundred steps. Without a range, from the
/// default `v`: 0 (or −2|v|) to 2|v|, by 1 for a whole non-zero default (a depth, a count),
/// else in a hundred steps; 0 to 1 for 0.
fn slider(p: &nlcsg_runtime::graph::Param) -> (f64, f64, f64) {
    let v = p.default;
    if let Some([lo, hi]) = p.range {
        // 0..1 is a share (a taper), 0..16 a count.
        let whole = [lo, hi, v].iter().all(|x| x.fract() == 0.0) && hi - lo > 1.0;
        let step = if whole || hi == lo {
            1.0
        } else {
            (hi - lo) / 100.0
        };
        return (lo, hi, step);
    }
    if v == 0.0 {
        return (0.0, 1.0, 0.01);
    }
    let max = 2.0 * v.abs();
    let min = if v < 0.0 { -max } else { 0.0 };
    let step = if v.fract() == 0.0 { 1.0 } else { max / 100.0 };
    (min, max, step)
}

/// The model's name and parameters as JSON: `{"name", "file", "params": [{"name", "value",
/// "min", "max", "step"}, …]}`; values are the server's `-D` over the defaults.
fn model_json(s: &Server, g: &Graph, name: &str) -> String {
    let values = g
        .values_with(&s.base.defines)
        .unwrap_or_else(|_| g.defaults());
    let params: Vec<String> = g
        .params
        .iter()
        .zip(&values)
        .filter(|(p, _)| !p.local)
        .map(|(p, &v)| {
            let (min, max, step) = slider(p);
            json::object(&[
                ("name", json::string(&p.name)),
                ("value", json::number(v)),
                ("min", json::number(min.min(v))),
                ("max", json::number(max.max(v))),
                ("step", json::number(step)),
            ])
        })
        .collect();
    json::object(&[
        ("name", json::string(name)),
        (
            "file",
            s.file
                .as_ref()
                .map_or("null".into(), |p| json::string(&p.display().to_string())),
        ),
        ("params", json::array(&params)),
    ])
}

async fn model_info(State(s): State<Arc<Server>>, headers: HeaderMap) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    let c = s.current();
    json(
        StatusCode::OK,
        model_json(&s, &c.target.graph, &c.target.name),
    )
}

fn no_file() -> Response {
    refused((
        StatusCode::NOT_FOUND,
        "this server shows a built-in model: there is no model file to edit (serve a .nlcsg file for that)".into(),
    ))
}

async fn get_source(State(s): State<Arc<Server>>, headers: HeaderMap) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    match &s.current().source {
        Some(text) => (
            [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
            text.clone(),
        )
            .into_response(),
        None => no_file(),
    }
}

/// A new text for the model file: checked, and when it has no mistakes, the model from now
/// on (200, the model's JSON); else 422 with `{"errors": [{"line", "column", "end_column",
/// "message"}], "report"}`. The file itself is not touched.
async fn edit(State(s): State<Arc<Server>>, headers: HeaderMap, text: String) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    if s.file.is_none() {
        return no_file();
    }
    let current = s.current();
    let name = current.target.name.clone();
    match model_file::check(&text, s.system.as_deref()) {
        Ok((file, _warnings)) => {
            let body = model_json(&s, &file.graph, &name);
            let next = Arc::new(Current {
                target: Target {
                    name,
                    graph: file.graph,
                    block: file.scene,
                    compiled: None,
                },
                source: Some(text),
            });
            *s.current.write().unwrap_or_else(|e| e.into_inner()) = next;
            s.edits.fetch_add(1, Ordering::Relaxed);
            json(StatusCode::OK, body)
        }
        Err(mistakes) => {
            let path = s.file.as_ref().map(|p| p.display().to_string());
            let report = model_file::report(
                path.as_deref().unwrap_or(&name),
                &text,
                &mistakes,
                codespan_reporting::diagnostic::Severity::Error,
            );
            let errors: Vec<String> = mistakes
                .iter()
                .map(|d| {
                    json::object(&[
                        ("line", d.line.to_string()),
                        ("column", d.column.to_string()),
                        ("end_column", d.end_column.to_string()),
                        ("message", json::string(&d.message)),
                    ])
                })
                .collect();
            json(
                StatusCode::UNPROCESSABLE_ENTITY,
                json::object(&[
                    ("errors", json::array(&errors)),
                    ("report", json::string(&report)),
                ]),
            )
        }
    }
}

/// Writes `text` to the model file, the one file this server may write.
async fn save(State(s): State<Arc<Server>>, headers: HeaderMap, text: String) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    let Some(path) = s.file.clone() else {
        return no_file();
    };
    let bytes = text.len();
    match tokio::task::spawn_blocking(move || std::fs::write(&path, text)).await {
        Ok(Ok(())) => {
            s.saves.fetch_add(1, Ordering::Relaxed);
            json(
                StatusCode::OK,
                json::object(&[
                    (
                        "saved",
                        json::string(
                            &s.file
                                .as_ref()
                                .map_or(String::new(), |p| p.display().to_string()),
                        ),
                    ),
                    ("bytes", bytes.to_string()),
                ]),
            )
        }
        Ok(Err(e)) => refused((
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("cannot write the model file: {e}"),
        )),
        Err(e) => refused((StatusCode::INTERNAL_SERVER_ERROR, e.to_string())),
    }
}

/// Server-sent events, one each time the newest render's progress changes:
/// `{"done": tiles, "total": tiles}`.
async fn progress(State(s): State<Arc<Server>>, headers: HeaderMap) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    let stream = futures_util::stream::unfold((s, (u64::MAX, 0)), |(s, last)| async move {
        loop {
            tokio::time::sleep(std::time::Duration::from_millis(100)).await;
            let now = s
                .newest
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .as_ref()
                .map_or((0, 0), |l: &Live| Progress::tiles(&l.progress));
            if now != last {
                let data =
                    json::object(&[("done", now.0.to_string()), ("total", now.1.to_string())]);
                return Some((
                    Ok::<_, std::convert::Infallible>(Event::default().data(data)),
                    (s, now),
                ));
            }
        }
    });
    Sse::new(stream)
        .keep_alive(KeepAlive::default())
        .into_response()
}

/// What the server has done: `{"renders", "cancelled", "edits", "saves"}` (renders started,
/// those stopped because a newer request superseded them, texts taken, files written).
async fn stats(State(s): State<Arc<Server>>, headers: HeaderMap) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    let n = |a: &AtomicU64| a.load(Ordering::Relaxed).to_string();
    json(
        StatusCode::OK,
        json::object(&[
            ("renders", n(&s.renders)),
            ("cancelled", n(&s.cancelled)),
            ("edits", n(&s.edits)),
            ("saves", n(&s.saves)),
        ]),
    )
}

async fn page(State(s): State<Arc<Server>>, headers: HeaderMap) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (
                header::CONTENT_SECURITY_POLICY,
                "default-src 'self'; img-src 'self' blob:; script-src 'unsafe-inline' 'self'; style-src 'unsafe-inline'",
            ),
        ],
        PAGE,
    )
        .into_response()
}

/// The page: the picture, a control per parameter, the camera on the mouse, the model file's
/// text, the figures of the last render.
const PAGE: &str = include_str!("page.html");

/// The `Host` values a server bound to `addr` answers to.
fn hosts_for(addr: SocketAddr) -> Vec<String> {
    let port = addr.port();
    let mut hosts = vec![format!("{}:{port}", addr.ip())];
    if addr.ip().is_loopback() {
        hosts.push(format!("localhost:{port}"));
        hosts.push(format!("127.0.0.1:{port}"));
    }
    hosts
}

/// A server for `model` bound to `addr` (port 0: any free port), running on a thread of its
/// own; returns the address it listens on.
pub fn spawn(
    model: &str,
    system: Option<&str>,
    flags: &RenderFlags,
    addr: SocketAddr,
) -> Result<SocketAddr> {
    let (listener, app, bound) = prepare(model, system, flags, addr)?;
    std::thread::spawn(move || {
        if let Ok(rt) = runtime() {
            let _ = rt.block_on(async move {
                let listener = tokio::net::TcpListener::from_std(listener)?;
                axum::serve(listener, app).await
            });
        }
    });
    Ok(bound)
}

fn runtime() -> Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_io()
        .enable_time()
        .build()
        .map_err(|e| Error::Internal(format!("cannot start the server's runtime: {e}")))
}

fn prepare(
    model: &str,
    system: Option<&str>,
    flags: &RenderFlags,
    addr: SocketAddr,
) -> Result<(std::net::TcpListener, Router, SocketAddr)> {
    let t = target(model, system)?;
    // The model and the flags are checked once, before anything listens.
    t.graph.values_with(&flags.defines)?;
    let (file, source) = if model_file::is_path(model) {
        let path = PathBuf::from(model);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::Io {
            path: model.to_string(),
            message: e.to_string(),
        })?;
        (Some(path), Some(text))
    } else {
        (None, None)
    };
    let listener = std::net::TcpListener::bind(addr)
        .map_err(|e| Error::Usage(format!("cannot listen on {addr}: {e}")))?;
    listener
        .set_nonblocking(true)
        .map_err(|e| Error::Internal(e.to_string()))?;
    let bound = listener
        .local_addr()
        .map_err(|e| Error::Internal(e.to_string()))?;
    let server = Arc::new(Server {
        model_arg: model.to_string(),
        system: system.map(str::to_string),
        file,
        current: RwLock::new(Arc::new(Current { target: t, source })),
        base: flags.clone(),
        hosts: hosts_for(bound),
        in_flight: tokio::sync::Semaphore::new(MAX_IN_FLIGHT),
        newest: Mutex::new(None),
        renders: AtomicU64::new(0),
        cancelled: AtomicU64::new(0),
        edits: AtomicU64::new(0),
        saves: AtomicU64::new(0),
    });
    let app = Router::new()
        .route("/", get(page))
        .route("/model", get(model_info))
        .route("/render.png", get(render_png))
        .route("/source", get(get_source).post(edit))
        .route("/save", axum::routing::post(save))
        .route("/progress", get(progress))
        .route("/stats", get(stats))
        .layer(DefaultBodyLimit::max(MAX_SOURCE_BYTES))
        .with_state(server);
    Ok((listener, app, bound))
}

/// `nlcsg serve`: listens on `ip:port` (loopback unless asked otherwise, with a warning) until
/// the process ends.
pub fn run(
    model: &str,
    system: Option<&str>,
    flags: &RenderFlags,
    ip: IpAddr,
    port: u16,
) -> Result<()> {
    if !ip.is_loopback() {
        eprintln!(
            "warning: serving on {ip}, not only this machine: anyone who can reach it can render (and read the model)"
        );
    }
    let (listener, app, bound) = prepare(model, system, flags, SocketAddr::new(ip, port))?;
    println!("serving {model} at http://{bound}/ (Ctrl-C to stop)");
    runtime()?.block_on(async move {
        let listener = tokio::net::TcpListener::from_std(listener)
            .map_err(|e| Error::Internal(e.to_string()))?;
        axum::serve(listener, app)
            .await
            .map_err(|e| Error::Internal(format!("the server stopped: {e}")))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sliders_span_the_range_or_twice_the_default() {
        let p = |default: f64, range: Option<[f64; 2]>| nlcsg_runtime::graph::Param {
            name: "p".into(),
            default,
            local: false,
            range,
        };
        assert_eq!(slider(&p(6.0, None)), (0.0, 12.0, 1.0));
        assert_eq!(slider(&p(0.0, None)), (0.0, 1.0, 0.01));
        assert_eq!(slider(&p(-0.5, None)), (-1.0, 1.0, 0.01));
        assert_eq!(slider(&p(0.25, None)), (0.0, 0.5, 0.005));
        assert_eq!(slider(&p(6.0, Some([0.0, 16.0]))), (0.0, 16.0, 1.0));
        assert_eq!(slider(&p(0.0, Some([0.0, 1.0]))), (0.0, 1.0, 0.01));
    }
}

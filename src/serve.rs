//! `nlcsg serve`: a page on 127.0.0.1 that shows a model's picture and re-renders it as its
//! parameters change. This is the server's core: the picture as a PNG (the same bytes as
//! `nlcsg render` with the same settings), the model's parameters, and the page; requests
//! whose `Host` or `Origin` is not the server's own are refused (DNS rebinding), and image
//! size, samples and renders in flight are bounded, each refusal a 4xx with a message. A
//! request that supersedes (the page's) stops the render before it, counted. Renders run on
//! rayon's threads (through `spawn_blocking`), never on the server's.

use crate::flags::{parse_epsilon, RenderFlags};
use crate::target::{render_cancellable, target, Target};
use axum::extract::{RawQuery, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use nlcsg_runtime::error::{Error, Result};
use nlcsg_runtime::render::Cancel;
use std::net::{IpAddr, SocketAddr};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::sync::Mutex;

/// The largest picture a request may ask for, a side.
pub const MAX_SIDE: u32 = 2048;
/// The most samples per pixel a request may ask for.
pub const MAX_SPP: u32 = 64;
/// Renders at once; more are refused (429) rather than queued.
pub const MAX_IN_FLIGHT: usize = 2;

struct Server {
    target: Target,
    base: RenderFlags,
    /// The `Host` values this server answers to.
    hosts: Vec<String>,
    in_flight: tokio::sync::Semaphore,
    /// The newest render that asked to supersede older ones (`supersede=1`, what the page
    /// sends): a newer one cancels it.
    newest: Mutex<Option<Cancel>>,
    renders: AtomicU64,
    cancelled: AtomicU64,
}

type Refusal = (StatusCode, String);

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

/// The render flags of a query: `width`, `height`, `spp`, `lod`, `epsilon` and `p.NAME` for a
/// parameter, over the flags the server was started with; and whether it supersedes the
/// renders before it (`supersede=1`).
fn flags_of(base: &RenderFlags, query: &str) -> std::result::Result<(RenderFlags, bool), Refusal> {
    let mut supersede = false;
    let bad = |m: String| (StatusCode::BAD_REQUEST, m);
    let mut f = RenderFlags {
        output: None,
        stats: false,
        no_progress: true,
        ..base.clone()
    };
    for pair in query.split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair
            .split_once('=')
            .ok_or_else(|| bad(format!("`{pair}` is not name=value")))?;
        let number = || {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("{k}: `{v}` is not a finite number")))
        };
        let whole = |max: u32| {
            let n: u32 = v
                .parse()
                .map_err(|_| bad(format!("{k}: `{v}` is not a whole number")))?;
            if n == 0 {
                return Err(bad(format!("{k} must be at least 1")));
            }
            if n > max {
                return Err((
                    StatusCode::PAYLOAD_TOO_LARGE,
                    format!("{k} = {n} is more than the {max} a request may ask for"),
                ));
            }
            Ok(n)
        };
        match k {
            "width" => f.width = Some(whole(MAX_SIDE)?),
            "height" => f.height = Some(whole(MAX_SIDE)?),
            "spp" => f.spp = Some(whole(MAX_SPP)?),
            "lod" => {
                let px = number()?;
                nlcsg_runtime::lod::check_pixels(px).map_err(|e| bad(e.to_string()))?;
                f.lod = Some(px);
            }
            "epsilon" => f.epsilon = Some(parse_epsilon(v).map_err(bad)?),
            "supersede" => supersede = v == "1",
            _ => match k.strip_prefix("p.") {
                Some(name) => {
                    let value = number()?;
                    f.defines.retain(|(n, _)| n != name);
                    f.defines.push((name.to_string(), value));
                }
                None => {
                    return Err(bad(format!(
                        "unknown field `{k}`; the fields are width, height, spp, lod, epsilon, supersede and p.<parameter>"
                    )))
                }
            },
        }
    }
    Ok((f, supersede))
}

fn refused((code, message): Refusal) -> Response {
    (
        code,
        [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
        message,
    )
        .into_response()
}

async fn render_png(
    State(s): State<Arc<Server>>,
    headers: HeaderMap,
    RawQuery(query): RawQuery,
) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    let (flags, supersede) = match flags_of(&s.base, query.as_deref().unwrap_or("")) {
        Ok(f) => f,
        Err(r) => return refused(r),
    };
    let Ok(permit) = s.in_flight.try_acquire() else {
        return refused((
            StatusCode::TOO_MANY_REQUESTS,
            format!("{MAX_IN_FLIGHT} renders are already running; try again"),
        ));
    };
    let cancel = Cancel::default();
    if supersede {
        let mut newest = s.newest.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(old) = newest.replace(cancel.clone()) {
            old.cancel();
        }
    }
    s.renders.fetch_add(1, Ordering::Relaxed);
    let server = s.clone();
    let done = tokio::task::spawn_blocking(move || {
        render_cancellable(&server.target, &flags, cancel).and_then(|r| {
            r.out
                .film
                .png_bytes()
                .map_err(|e| Error::Render(format!("cannot encode the picture: {e}")))
        })
    })
    .await;
    drop(permit);
    match done {
        Ok(Ok(png)) => ([(header::CONTENT_TYPE, "image/png")], png).into_response(),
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

/// The model's parameters as JSON: `{"name": …, "params": [{"name": …, "value": …}, …]}`.
async fn model_info(State(s): State<Arc<Server>>, headers: HeaderMap) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    let g = &s.target.graph;
    let values = g
        .values_with(&s.base.defines)
        .unwrap_or_else(|_| g.defaults());
    let params: Vec<String> = g
        .params
        .iter()
        .zip(&values)
        .filter(|(p, _)| !p.local)
        .map(|(p, v)| format!("{{\"name\":{},\"value\":{v}}}", json_string(&p.name)))
        .collect();
    let body = format!(
        "{{\"name\":{},\"params\":[{}]}}",
        json_string(&s.target.name),
        params.join(",")
    );
    ([(header::CONTENT_TYPE, "application/json")], body).into_response()
}

/// What the server has done: `{"renders": n, "cancelled": m}` (renders started, and those
/// stopped because a newer request superseded them).
async fn stats(State(s): State<Arc<Server>>, headers: HeaderMap) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    let body = format!(
        "{{\"renders\":{},\"cancelled\":{}}}",
        s.renders.load(Ordering::Relaxed),
        s.cancelled.load(Ordering::Relaxed)
    );
    ([(header::CONTENT_TYPE, "application/json")], body).into_response()
}

fn json_string(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o += "\\\"",
            '\\' => o += "\\\\",
            c if (c as u32) < 0x20 => o += &format!("\\u{:04x}", c as u32),
            c => o.push(c),
        }
    }
    o.push('"');
    o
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
                "default-src 'self'; script-src 'unsafe-inline' 'self'; style-src 'unsafe-inline'",
            ),
        ],
        PAGE,
    )
        .into_response()
}

/// The page: a slider per parameter, the picture re-rendered as they move (a quarter-size
/// picture first, then the full one; a newer request supersedes the older).
const PAGE: &str = include_str!("serve.html");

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
    let listener = std::net::TcpListener::bind(addr)
        .map_err(|e| Error::Usage(format!("cannot listen on {addr}: {e}")))?;
    listener
        .set_nonblocking(true)
        .map_err(|e| Error::Internal(e.to_string()))?;
    let bound = listener
        .local_addr()
        .map_err(|e| Error::Internal(e.to_string()))?;
    let server = Arc::new(Server {
        target: t,
        base: flags.clone(),
        hosts: hosts_for(bound),
        in_flight: tokio::sync::Semaphore::new(MAX_IN_FLIGHT),
        newest: Mutex::new(None),
        renders: AtomicU64::new(0),
        cancelled: AtomicU64::new(0),
    });
    let app = Router::new()
        .route("/", get(page))
        .route("/model", get(model_info))
        .route("/render.png", get(render_png))
        .route("/stats", get(stats))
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

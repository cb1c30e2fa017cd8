//! A model file's text: read (`GET /source`), replaced by a new text that the language crate
//! checks and the interpreter then runs (`POST /source`, mistakes at their line and column),
//! and written back to that one file on an explicit save (`POST /save`).

use super::{check_origin, json, model_json, refused, Current, Server};
use crate::model_file;
use crate::target::Target;
use axum::extract::State;
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use nlcsg_lang::front;
use nlcsg_runtime::interpreter::Interpreter;
use std::sync::atomic::Ordering;
use std::sync::Arc;

fn no_file() -> Response {
    refused((
        StatusCode::NOT_FOUND,
        "this server shows a built-in model: there is no model file to edit (serve a .nlcsg file for that)".into(),
    ))
}

pub(super) async fn get_source(State(s): State<Arc<Server>>, headers: HeaderMap) -> Response {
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

/// A new text for the model file: checked, and when it has no mistakes and its model builds
/// (with the server's `-D` where they still name parameters), the model from now on (200, the
/// model's JSON); else 422 with `{"errors": [{"line", "column", "end_column", "message"}],
/// "report"}` — a model that cannot be built (a recursion that never ends for these values, an
/// impossible argument) is one mistake at line 0, for it has no one place. The file itself is
/// not touched.
pub(super) async fn edit(
    State(s): State<Arc<Server>>,
    headers: HeaderMap,
    text: String,
) -> Response {
    if let Err(r) = check_origin(&s, &headers) {
        return refused(r);
    }
    if s.file.is_none() {
        return no_file();
    }
    let name = s.current().target.name.clone();
    let path = s
        .file
        .as_ref()
        .map_or_else(|| name.clone(), |p| p.display().to_string());
    let file = match model_file::check(&text, s.system.as_deref()) {
        Ok((file, _warnings)) => file,
        Err(mistakes) => {
            let report = model_file::report(
                &path,
                &text,
                &mistakes,
                codespan_reporting::diagnostic::Severity::Error,
            );
            return mistakes_response(&mistakes, &report);
        }
    };
    let defines: Vec<(String, f64)> = s
        .base
        .defines
        .iter()
        .filter(|(n, _)| file.graph.params.iter().any(|p| &p.name == n && !p.local))
        .cloned()
        .collect();
    let options = s.base.options();
    let built = tokio::task::spawn_blocking(move || {
        let built = file
            .graph
            .values_with(&defines)
            .and_then(|v| Interpreter::with_options(&file.graph, &v, options))
            .map(|_| ());
        (file, built)
    })
    .await;
    let file = match built {
        Ok((file, Ok(()))) => file,
        Ok((_, Err(e))) => {
            let mistake = front::Diagnostic {
                line: 0,
                column: 0,
                end_column: 0,
                message: format!("the model cannot be built: {e}"),
            };
            let report = format!("error: {path}: {}\n", mistake.message);
            return mistakes_response(&[mistake], &report);
        }
        Err(e) => return refused((StatusCode::INTERNAL_SERVER_ERROR, e.to_string())),
    };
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

/// 422 with the mistakes and the report the command line would print.
fn mistakes_response(mistakes: &[front::Diagnostic], report: &str) -> Response {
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
            ("report", json::string(report)),
        ]),
    )
}

/// Writes `text` to the model file, the one file this server may write.
pub(super) async fn save(
    State(s): State<Arc<Server>>,
    headers: HeaderMap,
    text: String,
) -> Response {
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

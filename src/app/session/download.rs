//! Saving files from the tuner: in the browser a download (a Blob URL clicked through an
//! anchor), natively a file in the working directory. "Download results" (a robustness map's
//! rows) is one call; "Download CSV", the recorded trace, is formatted over several frames by
//! [`super::export`], which hands its parts to the same browser download.

use crate::app::error::{AppError, AppResult};

/// Saves a robustness map's `results.jsonl`; the message says where, or why not.
pub fn save_results(fingerprint: &str, text: &str) -> AppResult<String> {
    let name = format!("results-{fingerprint}.jsonl");
    write(&name, text, "application/x-ndjson").map(|where_| format!("saved {where_}"))
}

/// The error of saving `name`.
pub fn save_error(name: &str, e: impl std::fmt::Display) -> AppError {
    AppError::Save {
        name: name.to_string(),
        message: e.to_string(),
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn write(name: &str, text: &str, _mime: &str) -> AppResult<String> {
    std::fs::write(name, text).map_err(|e| save_error(name, e))?;
    let path = std::env::current_dir()
        .map(|d| d.join(name).display().to_string())
        .unwrap_or_else(|_| name.to_string());
    Ok(path)
}

#[cfg(target_arch = "wasm32")]
fn write(name: &str, text: &str, mime: &str) -> AppResult<String> {
    let parts = js_sys::Array::of1(&wasm_bindgen::JsValue::from_str(text));
    offer(name, &parts, mime)
}

/// Offers the strings of `parts`, joined, as a file download named `name` (a Blob URL clicked
/// through an anchor, then revoked); returns the name.
#[cfg(target_arch = "wasm32")]
pub fn offer(name: &str, parts: &js_sys::Array, mime: &str) -> AppResult<String> {
    use wasm_bindgen::JsCast;
    let err = |e: wasm_bindgen::JsValue| save_error(name, format!("{e:?}"));
    let window = web_sys::window().ok_or_else(|| save_error(name, "no window"))?;
    let document = window
        .document()
        .ok_or_else(|| save_error(name, "no document"))?;
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type(mime);
    let blob = web_sys::Blob::new_with_str_sequence_and_options(parts, &opts).map_err(err)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(err)?;
    let a: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(err)?
        .dyn_into()
        .map_err(|_| save_error(name, "not an anchor"))?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    let _ = web_sys::Url::revoke_object_url(&url);
    Ok(name.to_string())
}

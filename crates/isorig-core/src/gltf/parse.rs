//! Reading a GLB back: header, chunk lengths and alignment checked.

use super::{CHUNK_BIN, CHUNK_JSON, GLB_MAGIC};
use serde_json::Value;

/// Split a GLB into its JSON and its BIN chunk, checking the header, the
/// lengths and the chunk alignment. For round-trip tests and tools.
pub fn parse_glb(bytes: &[u8]) -> Result<(Value, Vec<u8>), String> {
    let word = |at: usize| -> Result<u32, String> {
        bytes
            .get(at..at + 4)
            .and_then(|b| b.try_into().ok())
            .map(u32::from_le_bytes)
            .ok_or_else(|| format!("the file ends at byte {} inside a header", bytes.len()))
    };
    if word(0)? != GLB_MAGIC {
        return Err("not a GLB file (bad magic)".into());
    }
    if word(4)? != 2 {
        return Err(format!("GLB version {} (expected 2)", word(4)?));
    }
    if word(8)? as usize != bytes.len() {
        return Err(format!(
            "the header says {} bytes, the file has {}",
            word(8)?,
            bytes.len()
        ));
    }
    let mut at = 12;
    let mut json = None;
    let mut bin = Vec::new();
    while at < bytes.len() {
        let (len, kind) = (word(at)? as usize, word(at + 4)?);
        if len % 4 != 0 {
            return Err(format!("chunk at {at} has unaligned length {len}"));
        }
        let body = bytes
            .get(at + 8..at + 8 + len)
            .ok_or_else(|| format!("chunk at {at} runs past the end"))?;
        match kind {
            CHUNK_JSON => {
                json = Some(
                    serde_json::from_slice::<Value>(body)
                        .map_err(|e| format!("the JSON chunk does not parse: {e}"))?,
                )
            }
            CHUNK_BIN => bin = body.to_vec(),
            other => return Err(format!("unknown chunk type {other:#x}")),
        }
        at += 8 + len;
    }
    Ok((json.ok_or("no JSON chunk")?, bin))
}

//! The GLB container: a JSON chunk and a BIN chunk. The binary buffer is laid
//! out view by view before a byte of it is written, so the JSON (which gives
//! every view's offset and length) comes first and the vertex arrays are then
//! written straight from the mesh to the destination ([`Glb::write_to`]). A
//! file of 4.8M vertices is 320 MB: assembled in memory it was held twice at
//! the end (the buffer, then the file around it) on top of the mesh.

use super::{CHUNK_BIN, CHUNK_JSON, GLB_MAGIC};
use crate::Error;
use serde_json::{json, Map, Value};
use std::io::{self, Write};

/// Bytes handed to the writer at a time when a view is streamed.
const CHUNK: usize = 1 << 16;

/// Writes a streamed view's bytes.
type WriteFn<'a> = Box<dyn Fn(&mut dyn Write) -> io::Result<()> + 'a>;

/// A view's bytes: held (a few small arrays), or written from the mesh's own
/// arrays when the file is.
pub(super) enum Data<'a> {
    Held(Vec<u8>),
    Streamed { len: usize, write: WriteFn<'a> },
}

impl<'a> Data<'a> {
    /// `bytes` of each of `items`, in order, written when the file is.
    pub(super) fn each<T, const N: usize>(
        items: &'a [T],
        bytes: impl Fn(&T) -> [u8; N] + 'a,
    ) -> Data<'a> {
        Data::Streamed {
            len: items.len() * N,
            write: Box::new(move |out| {
                let mut buf = Vec::with_capacity(CHUNK + N);
                for item in items {
                    buf.extend_from_slice(&bytes(item));
                    if buf.len() >= CHUNK {
                        out.write_all(&buf)?;
                        buf.clear();
                    }
                }
                out.write_all(&buf)
            }),
        }
    }

    fn len(&self) -> usize {
        match self {
            Data::Held(bytes) => bytes.len(),
            Data::Streamed { len, .. } => *len,
        }
    }

    fn write(&self, out: &mut dyn Write) -> io::Result<()> {
        match self {
            Data::Held(bytes) => out.write_all(bytes),
            Data::Streamed { write, .. } => write(out),
        }
    }
}

/// The little-endian words of one item side by side: `le(p.to_array().map(f32::to_le_bytes))`.
/// `M` is the words' total size.
pub(super) fn le<const M: usize, const W: usize>(
    words: impl IntoIterator<Item = [u8; W]>,
) -> [u8; M] {
    let mut out = [0u8; M];
    for (slot, word) in out.chunks_exact_mut(W).zip(words) {
        slot.copy_from_slice(&word);
    }
    out
}

/// Binary buffer under construction, with its views and accessors.
pub(super) struct Bin<'a> {
    /// Each view's offset and bytes, in order.
    parts: Vec<(usize, Data<'a>)>,
    /// The buffer's length so far (the end of the last view).
    len: usize,
    pub(super) views: Vec<Value>,
    pub(super) accessors: Vec<Value>,
}

impl<'a> Bin<'a> {
    pub(super) fn new() -> Bin<'a> {
        Bin {
            parts: Vec::new(),
            len: 0,
            views: Vec::new(),
            accessors: Vec::new(),
        }
    }

    /// The buffer's length in bytes.
    pub(super) fn len(&self) -> usize {
        self.len
    }

    /// Append `data` as a new buffer view starting on a 4-byte boundary.
    pub(super) fn view(&mut self, data: Data<'a>, target: Option<u32>) -> usize {
        let offset = self.len.next_multiple_of(4);
        let mut v = json!({
            "buffer": 0,
            "byteOffset": offset,
            "byteLength": data.len(),
        });
        if let (Some(t), Value::Object(m)) = (target, &mut v) {
            m.insert("target".into(), json!(t));
        }
        self.len = offset + data.len();
        self.parts.push((offset, data));
        self.views.push(v);
        self.views.len() - 1
    }

    /// A buffer view and an accessor over it.
    pub(super) fn accessor(
        &mut self,
        data: Data<'a>,
        target: Option<u32>,
        component: u32,
        count: usize,
        kind: &str,
        bounds: Option<(Vec<f32>, Vec<f32>)>,
    ) -> usize {
        let view = self.view(data, target);
        let mut a = Map::new();
        a.insert("bufferView".into(), json!(view));
        a.insert("componentType".into(), json!(component));
        a.insert("count".into(), json!(count));
        a.insert("type".into(), json!(kind));
        if let Some((lo, hi)) = bounds {
            a.insert("min".into(), json!(lo));
            a.insert("max".into(), json!(hi));
        }
        self.accessors.push(Value::Object(a));
        self.accessors.len() - 1
    }
}

/// A GLB laid out and ready to write: its JSON, and its buffer's views, which
/// still borrow the mesh they are written from.
pub struct Glb<'a> {
    json: Vec<u8>,
    bin: Bin<'a>,
}

impl<'a> Glb<'a> {
    /// The file around `json` (the glTF JSON, whose buffer 0 is `bin`).
    pub(super) fn new(json: String, bin: Bin<'a>) -> Glb<'a> {
        let mut json = json.into_bytes();
        while json.len() % 4 != 0 {
            json.push(b' ');
        }
        Glb { json, bin }
    }

    /// The file's size in bytes.
    pub fn len(&self) -> usize {
        12 + 8 + self.json.len() + 8 + self.bin.len().next_multiple_of(4)
    }

    /// Never: a GLB has a header at least.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Write the file to `out`, the header first, the buffer view by view.
    pub fn write_to(&self, out: &mut dyn Write) -> io::Result<()> {
        let bin_len = self.bin.len().next_multiple_of(4);
        for word in [
            GLB_MAGIC,
            2,
            self.len() as u32,
            self.json.len() as u32,
            CHUNK_JSON,
        ] {
            out.write_all(&word.to_le_bytes())?;
        }
        out.write_all(&self.json)?;
        for word in [bin_len as u32, CHUNK_BIN] {
            out.write_all(&word.to_le_bytes())?;
        }
        let mut at = 0;
        for (offset, data) in &self.bin.parts {
            out.write_all(&[0; 4][..offset - at])?;
            data.write(out)?;
            at = offset + data.len();
        }
        out.write_all(&[0; 4][..bin_len - at])
    }

    /// The file's bytes.
    pub fn to_vec(&self) -> Result<Vec<u8>, Error> {
        let mut bytes = Vec::with_capacity(self.len());
        self.write_to(&mut bytes)
            .map_err(|e| Error::BadOption(format!("cannot write the GLB: {e}")))?;
        Ok(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gltf::parse_glb;

    #[test]
    fn views_are_aligned_padded_and_written_in_order() {
        let words: Vec<[u16; 3]> = (0..5000).map(|k| [k, k + 1, k + 2]).collect();
        let mut bin = Bin::new();
        assert_eq!(bin.view(Data::Held(vec![1, 2, 3]), None), 0);
        let streamed = Data::each(&words, |w| le::<6, 2>(w.map(u16::to_le_bytes)));
        assert_eq!(bin.view(streamed, Some(34963)), 1);
        assert_eq!(bin.views[1]["byteOffset"], 4);
        assert_eq!(bin.views[1]["byteLength"], 30_000);
        assert_eq!(bin.len(), 30_004);
        let glb = Glb::new("{\"buffers\":[]}".into(), bin);
        let bytes = glb.to_vec().unwrap();
        assert_eq!(bytes.len(), glb.len());
        let (json, data) = parse_glb(&bytes).unwrap();
        assert_eq!(json["buffers"], serde_json::json!([]));
        assert_eq!(data.len(), 30_004, "the chunk is padded to four bytes");
        assert_eq!(&data[..4], &[1, 2, 3, 0]);
        assert_eq!(&data[4..10], &[0, 0, 1, 0, 2, 0]);
        assert_eq!(&data[30_000..], &[0x88, 0x13, 0x89, 0x13], "5000 and 5001");
    }

    /// Accepts `room` bytes, then fails.
    struct Full {
        room: usize,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.room == 0 {
                return Err(io::ErrorKind::StorageFull.into());
            }
            let n = buf.len().min(self.room);
            self.room -= n;
            Ok(n)
        }

        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_failed_write_is_reported() {
        let values = vec![0.5f32; 100_000];
        let mut bin = Bin::new();
        bin.view(Data::each(&values, |v| v.to_le_bytes()), None);
        let glb = Glb::new("{}".into(), bin);
        assert!(glb.write_to(&mut Full { room: 200_000 }).is_err());
        assert!(glb.write_to(&mut Full { room: glb.len() }).is_ok());
    }
}

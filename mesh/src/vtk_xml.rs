//! Reading VTK's XML files (`.vtu` unstructured grids, `.vtp` poly data), as SimVascular
//! writes its `mesh-complete` folders: data arrays ASCII, inline base64 or appended (raw or
//! base64), uncompressed or zlib-compressed (`vtkZLibDataCompressor`), with 32- or 64-bit
//! headers. vtkio 0.6 does not read SimVascular's appended raw data, so this reads what it
//! needs: points, one cell block (`Cells` or `Polys`), and point and cell arrays.

use std::collections::HashMap;
use std::io::Read;

use base64::Engine;

use crate::tube::Point;

/// One piece of a VTK XML file, every number as f64 (node and cell numbers included: exact up
/// to 2^53).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct XmlPiece {
    pub points: Vec<Point>,
    /// The cells (`Cells` of a `.vtu`, `Polys` of a `.vtp`): connectivity, the end of each
    /// cell in it, and (`.vtu` only) each cell's VTK type.
    pub connectivity: Vec<f64>,
    pub offsets: Vec<f64>,
    pub types: Vec<f64>,
    pub point_data: HashMap<String, Vec<f64>>,
    pub cell_data: HashMap<String, Vec<f64>>,
}

impl XmlPiece {
    /// The cells' node lists.
    pub fn cells(&self) -> Result<Vec<Vec<usize>>, String> {
        let mut start = 0;
        let mut cells = Vec::with_capacity(self.offsets.len());
        for &end in &self.offsets {
            let end = end as usize;
            if end < start || end > self.connectivity.len() {
                return Err(format!("cell offsets are not increasing within the {} connectivity entries", self.connectivity.len()));
            }
            cells.push(self.connectivity[start..end].iter().map(|&i| i as usize).collect());
            start = end;
        }
        Ok(cells)
    }
}

fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let at = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    let end = tag[at..].find('"')? + at;
    Some(&tag[at..end])
}

/// Read a `.vtu` or `.vtp` file's bytes; `what` names it in errors.
pub fn read(bytes: &[u8], what: &str) -> Result<XmlPiece, String> {
    let fail = |m: String| format!("{what}: {m}");
    let appended_at = bytes.windows(13).position(|w| w == b"<AppendedData");
    let head = std::str::from_utf8(&bytes[..appended_at.unwrap_or(bytes.len())]).map_err(|_| fail("its XML is not UTF-8 text".into()))?;
    let root_at = head.find("<VTKFile").ok_or_else(|| fail("not a VTK XML file (no <VTKFile>)".into()))?;
    let root = &head[root_at..root_at + head[root_at..].find('>').ok_or_else(|| fail("<VTKFile> is not closed".into()))?];
    if attribute(root, "byte_order") == Some("BigEndian") {
        return Err(fail("big-endian data; write it little-endian".into()));
    }
    let format = Format {
        wide_header: attribute(root, "header_type") == Some("UInt64"),
        compressed: match attribute(root, "compressor") {
            None => false,
            Some("vtkZLibDataCompressor") => true,
            Some(other) => return Err(fail(format!("compressor {other}; only zlib (vtkZLibDataCompressor) or none is read"))),
        },
    };
    // The appended block: after the '_' that follows its tag.
    let appended = match appended_at {
        None => None,
        Some(at) => {
            let close = bytes[at..].iter().position(|&b| b == b'>').ok_or_else(|| fail("<AppendedData> is not closed".into()))? + at;
            let tag = std::str::from_utf8(&bytes[at..close]).unwrap_or("");
            let underscore = bytes[close..].iter().position(|&b| b == b'_').ok_or_else(|| fail("<AppendedData> has no '_' before its data".into()))? + close;
            Some((attribute(tag, "encoding").unwrap_or("raw") == "base64", &bytes[underscore + 1..]))
        }
    };
    let mut piece = XmlPiece::default();
    let mut section = "";
    let mut inline_text: &str;
    let mut rest = head;
    while let Some(open) = rest.find('<') {
        let close = rest[open..].find('>').ok_or_else(|| fail("a tag is not closed".into()))? + open;
        let tag = &rest[open..close];
        let name: String = tag[1..].chars().take_while(|c| c.is_alphanumeric() || *c == '/').collect();
        let mut after = &rest[close + 1..];
        match name.as_str() {
            "PointData" | "CellData" | "Points" | "Cells" | "Polys" | "Verts" | "Lines" | "Strips" => section = if tag.ends_with('/') { "" } else { name_static(&name) },
            n if n.starts_with('/') => section = if ["/PointData", "/CellData", "/Points", "/Cells", "/Polys", "/Verts", "/Lines", "/Strips"].contains(&n) { "" } else { section },
            "DataArray" => {
                let array = attribute(tag, "Name").unwrap_or("").to_string();
                let kind = attribute(tag, "type").ok_or_else(|| fail(format!("data array '{array}' has no type")))?;
                // Appended by its format (VTK may give the element children, such as
                // <InformationKey>, so it need not be self-closing); inline text ends at the first
                // child.
                let appended_array = attribute(tag, "format") == Some("appended");
                if !tag.ends_with('/') {
                    let end = after.find("</DataArray>").ok_or_else(|| fail(format!("data array '{array}' is not closed")))?;
                    let text = &after[..end];
                    inline_text = &text[..text.find('<').unwrap_or(text.len())];
                    after = &after[end..];
                } else {
                    inline_text = "";
                }
                let values = if appended_array {
                    let (base64, data) = appended.ok_or_else(|| fail(format!("data array '{array}' is appended, but the file has no <AppendedData>")))?;
                    let offset: usize = attribute(tag, "offset").and_then(|o| o.trim().parse().ok()).ok_or_else(|| fail(format!("data array '{array}' has no offset")))?;
                    let data = data.get(offset..).ok_or_else(|| fail(format!("data array '{array}' starts beyond the file's end")))?;
                    format.appended(data, base64, kind).map_err(|e| fail(format!("data array '{array}': {e}")))?
                } else {
                    let text = inline_text.trim();
                    match attribute(tag, "format").unwrap_or("ascii") {
                        "ascii" => text.split_whitespace().map(|x| x.parse::<f64>()).collect::<Result<Vec<_>, _>>().map_err(|e| fail(format!("data array '{array}': {e}")))?,
                        "binary" => format.inline(text, kind).map_err(|e| fail(format!("data array '{array}': {e}")))?,
                        other => return Err(fail(format!("data array '{array}' has format {other}"))),
                    }
                };
                match (section, array.as_str()) {
                    ("Points", _) => {
                        if values.len() % 3 != 0 {
                            return Err(fail(format!("{} point coordinates are not triples", values.len())));
                        }
                        piece.points = values.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
                    }
                    ("Cells" | "Polys", "connectivity") => piece.connectivity = values,
                    ("Cells" | "Polys", "offsets") => piece.offsets = values,
                    ("Cells", "types") => piece.types = values,
                    ("PointData", _) => drop(piece.point_data.insert(array, values)),
                    ("CellData", _) => drop(piece.cell_data.insert(array, values)),
                    _ => {}
                }
            }
            _ => {}
        }
        rest = after;
    }
    Ok(piece)
}

fn name_static(name: &str) -> &'static str {
    match name {
        "PointData" => "PointData",
        "CellData" => "CellData",
        "Points" => "Points",
        "Cells" => "Cells",
        "Polys" => "Polys",
        _ => "other",
    }
}

struct Format {
    wide_header: bool,
    compressed: bool,
}

impl Format {
    fn header_size(&self) -> usize {
        if self.wide_header {
            8
        } else {
            4
        }
    }

    fn header_word(&self, b: &[u8], k: usize) -> Result<usize, String> {
        let h = self.header_size();
        let w = b.get(k * h..(k + 1) * h).ok_or("the data ends inside its header")?;
        Ok(if self.wide_header { u64::from_le_bytes(w.try_into().unwrap()) as usize } else { u32::from_le_bytes(w.try_into().unwrap()) as usize })
    }

    /// The header's length in bytes, read from its first words.
    fn header_length(&self, b: &[u8]) -> Result<usize, String> {
        Ok(if self.compressed { (3 + self.header_word(b, 0)?) * self.header_size() } else { self.header_size() })
    }

    /// The data bytes after a header, decompressed.
    fn payload(&self, header: &[u8], data: &[u8]) -> Result<Vec<u8>, String> {
        if !self.compressed {
            let n = self.header_word(header, 0)?;
            return data.get(..n).map(|d| d.to_vec()).ok_or_else(|| "the data ends early".into());
        }
        let blocks = self.header_word(header, 0)?;
        let (size, last) = (self.header_word(header, 1)?, self.header_word(header, 2)?);
        // No capacity from the header's words: a damaged one would ask for gigabytes.
        let mut out = Vec::new();
        let mut at = 0;
        for k in 0..blocks {
            let length = self.header_word(header, 3 + k)?;
            let block = data.get(at..at + length).ok_or("the compressed data ends early")?;
            let expected = if k + 1 == blocks && last != 0 { last } else { size };
            let before = out.len();
            // At most one byte more than the block should hold, so a damaged block cannot inflate
            // without bound.
            flate2::read::ZlibDecoder::new(block).take(expected as u64 + 1).read_to_end(&mut out).map_err(|e| format!("cannot decompress: {e}"))?;
            if out.len() - before != expected {
                return Err(format!("block {k} decompressed to {} bytes, not {expected}", out.len() - before));
            }
            at += length;
        }
        Ok(out)
    }

    fn appended(&self, data: &[u8], base64: bool, kind: &str) -> Result<Vec<f64>, String> {
        if base64 {
            // Header and data are encoded apart; the header's characters come first.
            let text = std::str::from_utf8(data).map_err(|_| "appended base64 data is not text")?;
            return self.inline(text.split(['<', ' ', '\n']).next().unwrap_or(""), kind);
        }
        let header = data.get(..self.header_length(data)?).ok_or("the data ends inside its header")?;
        values(&self.payload(header, &data[header.len()..])?, kind)
    }

    /// Base64 (inline, or appended from its offset): the header encoded on its own, then the
    /// data (VTK's way), or both as one string (the same characters when the header's length
    /// is a multiple of 3). Only the characters the header accounts for are read, so that an
    /// appended array stops where the next begins.
    fn inline(&self, text: &str, kind: &str) -> Result<Vec<f64>, String> {
        let engine = base64::engine::general_purpose::STANDARD;
        let decode = |t: &str| engine.decode(t.as_bytes()).map_err(|e| format!("bad base64: {e}"));
        let text: String = text.chars().filter(|c| !c.is_whitespace()).collect();
        let chars = |bytes: usize| bytes.div_ceil(3) * 4;
        let first = decode(text.get(..chars(self.header_size())).ok_or("no header")?)?;
        let length = self.header_length(&first)?;
        let head = text.get(..chars(length)).ok_or("the data ends inside its header")?;
        let apart = length % 3 != 0 && head.ends_with('=');
        // Joint, the header's last characters carry the data's first bytes as well.
        let mut header = decode(head)?;
        if header.len() < length {
            return Err("the data ends inside its header".into());
        }
        header.truncate(length);
        let data_length = if self.compressed { (0..self.header_word(&header, 0)?).map(|k| self.header_word(&header, 3 + k)).sum::<Result<usize, String>>()? } else { self.header_word(&header, 0)? };
        let data = if apart {
            decode(text.get(chars(length)..chars(length) + chars(data_length)).ok_or("the data ends early")?)?
        } else {
            let all = decode(text.get(..chars(length + data_length)).ok_or("the data ends early")?)?;
            all[length..].to_vec()
        };
        values(&self.payload(&header, &data)?, kind)
    }
}

fn values(b: &[u8], kind: &str) -> Result<Vec<f64>, String> {
    macro_rules! read {
        ($t:ty) => {
            b.chunks_exact(std::mem::size_of::<$t>()).map(|c| <$t>::from_le_bytes(c.try_into().unwrap()) as f64).collect()
        };
    }
    Ok(match kind {
        "Int8" => read!(i8),
        "UInt8" => read!(u8),
        "Int16" => read!(i16),
        "UInt16" => read!(u16),
        "Int32" => read!(i32),
        "UInt32" => read!(u32),
        "Int64" => read!(i64),
        "UInt64" => read!(u64),
        "Float32" => read!(f32),
        "Float64" => read!(f64),
        other => return Err(format!("type {other} is not read")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    /// A triangle pair as poly data, its `GlobalNodeID` written as `format` gives it.
    fn poly(format: &str, ids: &str, compressor: &str) -> String {
        format!(
            "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\"{compressor}>\n<PolyData>\n<Piece NumberOfPoints=\"4\" NumberOfPolys=\"2\">\n\
             <PointData><DataArray type=\"Int32\" Name=\"GlobalNodeID\" format=\"{format}\">{ids}</DataArray></PointData>\n\
             <Points><DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 1 1 0 0 1 0</DataArray></Points>\n\
             <Polys><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">0 1 2 0 2 3</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">3 6</DataArray></Polys>\n\
             </Piece>\n</PolyData>\n</VTKFile>\n"
        )
    }

    fn b64(bytes: &[u8]) -> String {
        base64::engine::general_purpose::STANDARD.encode(bytes)
    }

    #[test]
    fn ascii_base64_and_compressed_arrays_read_the_same() {
        let ids: Vec<u8> = [7i32, 8, 9, 10].iter().flat_map(|v| v.to_le_bytes()).collect();
        let expected = vec![7.0, 8.0, 9.0, 10.0];
        let ascii = read(poly("ascii", "7 8 9 10", "").as_bytes(), "ascii.vtp").unwrap();
        assert_eq!(ascii.point_data["GlobalNodeID"], expected);
        assert_eq!(ascii.cells().unwrap(), vec![vec![0, 1, 2], vec![0, 2, 3]]);
        assert_eq!(ascii.points[2], [1.0, 1.0, 0.0]);
        // Inline base64, uncompressed: the 4-byte size header and the data, encoded apart (VTK)
        // or together.
        let size = (ids.len() as u32).to_le_bytes();
        for text in [format!("{}{}", b64(&size), b64(&ids)), b64(&[&size[..], &ids].concat())] {
            let piece = read(poly("binary", &text, "").as_bytes(), "inline.vtp").unwrap();
            assert_eq!(piece.point_data["GlobalNodeID"], expected, "{text}");
        }
        // zlib-compressed, one block, the header encoded apart.
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(&ids).unwrap();
        let packed = z.finish().unwrap();
        let header: Vec<u8> = [1u32, 16, 16, packed.len() as u32].iter().flat_map(|v| v.to_le_bytes()).collect();
        let zipped = " compressor=\"vtkZLibDataCompressor\"";
        let piece = read(poly("binary", &format!("{}{}", b64(&header), b64(&packed)), zipped).as_bytes(), "zlib.vtp").unwrap();
        assert_eq!(piece.point_data["GlobalNodeID"], expected);
        // A damaged block, a wrong size, an unknown compressor.
        let mut bad = packed.clone();
        bad[3] ^= 0xff;
        let e = read(poly("binary", &format!("{}{}", b64(&header), b64(&bad)), zipped).as_bytes(), "bad.vtp").unwrap_err();
        assert!(e.starts_with("bad.vtp: data array 'GlobalNodeID': "), "{e}");
        let e = read(poly("ascii", "7 8 9 10", " compressor=\"vtkLZ4DataCompressor\"").as_bytes(), "lz4.vtp").unwrap_err();
        assert!(e.contains("only zlib"), "{e}");
        let e = read(b"solid cube", "cube.stl").unwrap_err();
        assert!(e.contains("cube.stl: not a VTK XML file"), "{e}");
    }

    /// Poly data whose `GlobalNodeID` and a second array are appended: `encoding` raw or base64,
    /// `header` UInt32 or UInt64, the first array with a child element as ParaView writes it.
    fn appended(encoding: &str, header: &str, data: &[u8], second: usize) -> Vec<u8> {
        let head = format!(
            "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"{header}\">\n<PolyData>\n<Piece NumberOfPoints=\"4\" NumberOfPolys=\"2\">\n\
             <PointData><DataArray type=\"Int32\" Name=\"GlobalNodeID\" format=\"appended\" offset=\"0\"><InformationKey name=\"L2_NORM_RANGE\"/></DataArray>\
             <DataArray type=\"Int32\" Name=\"Second\" format=\"appended\" offset=\"{second}\"/></PointData>\n\
             <Points><DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 1 1 0 0 1 0</DataArray></Points>\n\
             <Polys><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">0 1 2 0 2 3</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">3 6</DataArray></Polys>\n\
             </Piece>\n</PolyData>\n<AppendedData encoding=\"{encoding}\">\n_"
        );
        [head.as_bytes(), data, b"\n</AppendedData>\n</VTKFile>\n"].concat()
    }

    #[test]
    fn appended_arrays_raw_or_base64_with_either_header_read_where_their_offsets_say() {
        let ids: Vec<u8> = [7i32, 8, 9, 10].iter().flat_map(|v| v.to_le_bytes()).collect();
        let other: Vec<u8> = [1i32, 2, 3, 4].iter().flat_map(|v| v.to_le_bytes()).collect();
        let check = |bytes: Vec<u8>, what: &str| {
            let piece = read(&bytes, what).unwrap();
            assert_eq!(piece.point_data["GlobalNodeID"], vec![7.0, 8.0, 9.0, 10.0], "{what}");
            assert_eq!(piece.point_data["Second"], vec![1.0, 2.0, 3.0, 4.0], "{what}");
        };
        // Raw, 64-bit sizes.
        let size = (ids.len() as u64).to_le_bytes();
        let first = [&size[..], &ids].concat();
        check(appended("raw", "UInt64", &[&first[..], &size, &other].concat(), first.len()), "raw64.vtp");
        // Base64, 32-bit sizes, each array's header and data encoded apart.
        let size = (ids.len() as u32).to_le_bytes();
        let first = format!("{}{}", b64(&size), b64(&ids));
        let data = format!("{first}{}{}", b64(&size), b64(&other));
        check(appended("base64", "UInt32", data.as_bytes(), first.len()), "base64.vtp");
    }
}

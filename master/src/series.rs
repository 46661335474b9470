//! The columns of series.csv: time, then each output element. Numbers are written so that
//! they read back to the same bits (Real, Integer and Enumeration as they are, Boolean as 0
//! or 1); a String output is a quoted text cell (RFC 4180: quotes doubled), so that a comma in
//! it does not split the row.

use crate::failure::{call_failed, At, Failure};
use crate::run::Runner;
use crate::values;
use fmi::model_description::BaseType;

/// `text` as one CSV cell.
pub fn quoted(text: &str) -> String {
    format!("\"{}\"", text.replace('"', "\"\""))
}

/// The cells of one series.csv row, text cells unquoted: the inverse of the writer.
pub fn split(line: &str) -> Vec<String> {
    let (mut cells, mut cell, mut quoted_cell, mut chars) = (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted_cell && chars.peek() == Some(&'"') => {
                chars.next();
                cell.push('"');
            }
            '"' => quoted_cell = !quoted_cell,
            ',' if !quoted_cell => cells.push(std::mem::take(&mut cell)),
            c => cell.push(c),
        }
    }
    cells.push(cell);
    cells
}

impl Runner {
    pub fn output_header(&self) -> Vec<String> {
        let mut h = vec!["time".to_string()];
        for p in &self.outputs {
            if p.vrs.len() == 1 {
                h.push(p.name.clone());
            } else {
                h.extend((1..=p.vrs.len()).map(|i| format!("{}[{i}]", p.name)));
            }
        }
        h
    }

    /// The row of series.csv after step `step` (at time t), into `line` (without its newline).
    pub fn output_line(&mut self, step: u64, t: f64, line: &mut String) -> Result<(), Failure> {
        line.clear();
        let mut digits = zmij::Buffer::new();
        line.push_str(digits.format(t));
        let at = At { step, t, iteration: 0, init: false };
        for (p, link) in self.outputs.iter().zip(&self.output_link) {
            let comp = &mut self.components[p.component];
            if p.kind == BaseType::String {
                let texts = comp.timed(|s| s.get_string(&p.vrs)).map_err(|e| call_failed(&comp.name, at, e))?;
                for text in texts {
                    line.push(',');
                    line.push_str(&quoted(&text));
                }
                continue;
            }
            // The numbers go through a buffer that keeps its capacity from step to step.
            let cells = &mut self.row;
            cells.resize(p.vrs.len(), 0.0);
            match link {
                Some(l) => cells.copy_from_slice(&self.links[*l].buf),
                None => comp.timed(|s| values::get(s, p.kind, &p.vrs, cells)).map_err(|e| call_failed(&comp.name, at, e))?,
            }
            if let Some(k) = cells.iter().position(|v| !v.is_finite()) {
                return Err(Failure::diverged(format!("output '{}' element {} of component '{}' is {} after step {} (t = {t})", p.name, k + 1, comp.name, cells[k], at.step)));
            }
            // Shortest round-trip digits (zmij): the digits of `{:?}`, several times faster; the
            // spelling differs for 1e-5 ≤ |v| < 1e-4 (fixed, 0.0000166) and |v| ≥ 1e16 (1e+16).
            for &v in cells.iter() {
                line.push(',');
                line.push_str(digits.format(v));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_text_cell_keeps_its_commas_and_quotes() {
        let text = r#"even, so "far""#;
        assert_eq!(super::quoted(text), r#""even, so ""far""""#);
        assert_eq!(super::split(&format!("0.5,{},1.0", super::quoted(text))), ["0.5", text, "1.0"]);
        assert_eq!(super::split("1,,2"), ["1", "", "2"]);
    }
}

//! Shortest Dubins paths for CSV queries.
//!
//! Reads rows `x0,y0,th0,x1,y1,th1,rho` (metres, radians; a header line is optional)
//! on standard input and prints `length,word` per row, the length with 17 significant
//! digits. A bad row prints its row number and the reason on standard error and
//! gives no output line; the remaining rows are still answered, and the exit code is
//! 2.
//!
//! ```text
//! $ printf '0,0,0,1,1,1.5707963267948966,1\n' | cargo run --release -p geometry --example dubins
//! 1.5707963267948966,LSR
//! ```

use std::io::{self, BufRead, BufWriter, Write};
use std::process::ExitCode;

use geometry::{DubinsPath, Pose};

/// `x` with 17 significant digits, in plain notation where that is readable.
fn sig17(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    let exponent = x.abs().log10().floor() as i32;
    if (-5..17).contains(&exponent) {
        let decimals = (16 - exponent).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.16e}")
    }
}

fn parse_row(line: &str) -> Result<[f64; 7], String> {
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    if fields.len() != 7 {
        return Err(format!("expected 7 fields x0,y0,th0,x1,y1,th1,rho, got {}", fields.len()));
    }
    const NAMES: [&str; 7] = ["x0", "y0", "th0", "x1", "y1", "th1", "rho"];
    let mut out = [0.0; 7];
    for (i, field) in fields.iter().enumerate() {
        out[i] = field.parse().map_err(|_| format!("field {} ({}) is not a number: {field:?}", i + 1, NAMES[i]))?;
    }
    Ok(out)
}

/// Answers every row of `input` on `out`, reports bad rows on `err`, and returns the
/// exit code: 0, 1 when output could not be written, 2 when a row was bad.
fn run(input: impl BufRead, mut out: impl Write, mut err: impl Write) -> u8 {
    let mut failed = false;
    for (index, line) in input.lines().enumerate() {
        let row = index + 1;
        let line = match line {
            Ok(l) => l,
            Err(e) => {
                let _ = writeln!(err, "row {row}: cannot read input: {e}");
                return 2;
            }
        };
        if line.trim().is_empty() {
            continue;
        }
        // A first line whose first field is not a number is the optional header.
        if row == 1 && line.split(',').next().is_some_and(|f| f.trim().parse::<f64>().is_err()) {
            continue;
        }
        let answer = parse_row(&line).and_then(|[x0, y0, th0, x1, y1, th1, rho]| {
            DubinsPath::shortest(Pose::new(x0, y0, th0), Pose::new(x1, y1, th1), rho).map_err(|e| e.to_string())
        });
        match answer {
            Ok(path) => {
                if writeln!(out, "{},{}", sig17(path.length()), path.word()).is_err() {
                    return 1;
                }
            }
            Err(reason) => {
                let _ = writeln!(err, "row {row}: {reason}");
                failed = true;
            }
        }
    }
    if out.flush().is_err() {
        return 1;
    }
    if failed { 2 } else { 0 }
}

fn main() -> ExitCode {
    let stdout = io::stdout();
    ExitCode::from(run(io::stdin().lock(), BufWriter::new(stdout.lock()), io::stderr()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn answer(input: &str) -> (u8, String, String) {
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let code = run(input.as_bytes(), &mut out, &mut err);
        (code, String::from_utf8(out).unwrap(), String::from_utf8(err).unwrap())
    }

    #[test]
    fn good_rows_with_and_without_header() {
        let rows = "0,0,0,1,1,1.5707963267948966,1\n0,0,0,10,0,0,2\n";
        for input in [rows.to_string(), format!("x0,y0,th0,x1,y1,th1,rho\n{rows}")] {
            let (code, out, err) = answer(&input);
            assert_eq!(code, 0, "{err}");
            // (The quarter turn to fl(π/2) is LSR at its tangency: LSL itself, taken exactly, loops.)
            assert_eq!(out, "1.5707963267948966,LSR\n10.000000000000000,LSL\n");
        }
    }

    #[test]
    fn bad_rows_are_named_and_exit_2() {
        let (code, out, err) = answer("1,2,abc,3,4,5,1\n0,0,0,1,1,1\n0,0,0,1,1,1,-1\n0,0,0,0,0,0,1\n");
        assert_eq!(code, 2);
        assert_eq!(out, "0,LSL\n");
        assert!(err.contains("row 1: field 3 (th0) is not a number"), "{err}");
        assert!(err.contains("row 2: expected 7 fields"), "{err}");
        assert!(err.contains("row 3: radius must be finite and positive, got -1"), "{err}");
    }

    #[test]
    fn seventeen_significant_digits() {
        assert_eq!(sig17(std::f64::consts::PI), "3.1415926535897931");
        assert_eq!(sig17(1234.5), "1234.5000000000000");
        assert_eq!(sig17(1e-9), "1.0000000000000001e-9");
        assert_eq!(sig17(0.0), "0");
    }
}

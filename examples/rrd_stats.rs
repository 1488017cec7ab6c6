//! Prints what an `.rrd` recording holds: per entity path, the chunks, rows and bytes (Arrow
//! memory) of its data, the largest first, so a growing recording shows where it grew.
//!
//! Usage: `cargo run --example rrd_stats -- run.rrd`

use std::collections::BTreeMap;
use std::io::BufReader;

use rerun::log::LogMsg;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).ok_or("usage: rrd_stats FILE.rrd")?;
    let file = std::fs::File::open(&path)?;
    // entity path -> (chunks, rows, bytes)
    let mut stats: BTreeMap<String, (usize, usize, usize)> = BTreeMap::new();
    for msg in re_log_encoding::DecoderApp::decode_lazy(BufReader::new(file)) {
        if let LogMsg::ArrowMsg(_, arrow) = &msg? {
            let chunk = rerun::log::Chunk::from_arrow_msg(arrow)?;
            let e = stats.entry(chunk.entity_path().to_string()).or_default();
            e.0 += 1;
            e.1 += chunk.num_rows();
            // the sliced bytes of each column (a decoded message shares one buffer).
            e.2 += arrow
                .batch
                .columns()
                .iter()
                .map(|c| c.to_data().get_slice_memory_size().unwrap_or(0))
                .sum::<usize>();
        }
    }
    let mut rows: Vec<_> = stats.into_iter().collect();
    rows.sort_by_key(|(_, s)| std::cmp::Reverse(s.2));
    let total: usize = rows.iter().map(|(_, s)| s.2).sum();
    println!("{:>10} {:>7} {:>7}  entity", "bytes", "chunks", "rows");
    for (entity, (chunks, n, bytes)) in &rows {
        println!("{bytes:>10} {chunks:>7} {n:>7}  {entity}");
    }
    println!(
        "{total:>10} total (file: {} bytes)",
        std::fs::metadata(&path)?.len()
    );
    Ok(())
}

//! What an MCAP recording of smpc holds: every channel's topic, schema and message count,
//! and the time it spans.
//!
//!     cargo run --release --example mcap_summary -- out/compare/mcap/ellipse_milp.mcap

use std::collections::BTreeMap;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Some(path) = std::env::args().nth(1) else {
        return Err("usage: mcap_summary FILE.mcap".into());
    };
    let bytes = std::fs::read(&path)?;
    let mut channels: BTreeMap<String, (String, String, u64, usize)> = BTreeMap::new();
    let (mut first_ns, mut last_ns) = (u64::MAX, 0);
    for message in mcap::MessageStream::new(&bytes)? {
        let m = message?;
        let schema = m
            .channel
            .schema
            .as_ref()
            .map_or(String::new(), |s| s.name.clone());
        let entry = channels.entry(m.channel.topic.clone()).or_insert((
            schema,
            m.channel.message_encoding.clone(),
            0,
            0,
        ));
        entry.2 += 1;
        entry.3 += m.data.len();
        first_ns = first_ns.min(m.log_time);
        last_ns = last_ns.max(m.log_time);
    }
    let span_s = last_ns.saturating_sub(first_ns) as f64 * 1e-9;
    println!("{path}: {} bytes, {span_s:.2} s of messages", bytes.len());
    println!("| topic | schema | encoding | messages | bytes (uncompressed) |");
    println!("|---|---|---|---|---|");
    for (topic, (schema, encoding, count, size)) in &channels {
        println!("| `{topic}` | `{schema}` | {encoding} | {count} | {size} |");
    }
    Ok(())
}

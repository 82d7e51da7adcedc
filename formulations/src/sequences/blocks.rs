//! Move blocks: a horizon cut into blocks that each hold one mode, and how many sequences
//! they give (Remark 3.1's motion policy).

use crate::error::{Error, Result};

/// Largest horizon accepted.
pub const MAX_HORIZON: usize = 50;

/// Most sequences per robot the enumerated model accepts (m^blocks).
pub const MAX_SEQUENCES: usize = 4096;

/// Number of blocked sequences, or `None` when it passes [`MAX_SEQUENCES`].
pub fn sequence_count(modes: usize, blocks: usize) -> Option<usize> {
    let count = (modes as u128).checked_pow(blocks as u32)?;
    (count <= MAX_SEQUENCES as u128).then_some(count as usize)
}

/// Checks move blocks (`settings.move_blocks`): empty, or lengths of at least 1 that add up
/// to the horizon.
pub fn check_move_blocks(blocks: &[usize], horizon: usize) -> Result<()> {
    if !blocks.is_empty() && (blocks.contains(&0) || blocks.iter().sum::<usize>() != horizon) {
        return Err(Error::invalid(
            "settings.move_blocks",
            format!(
                "block lengths must be >= 1 and add up to the horizon {horizon}, got {blocks:?}"
            ),
        ));
    }
    Ok(())
}

/// The move block of every step of a horizon cut into `move_blocks` (empty: `[1, 1, N - 2]`).
pub fn block_of_step(horizon: usize, move_blocks: &[usize]) -> Vec<usize> {
    if move_blocks.is_empty() {
        return (0..horizon).map(|t| t.min(2)).collect();
    }
    move_blocks
        .iter()
        .enumerate()
        .flat_map(|(b, &len)| std::iter::repeat_n(b, len))
        .collect()
}

/// Number of move blocks in `block_of_step`.
pub fn block_count(block_of_step: &[usize]) -> usize {
    block_of_step.last().map_or(0, |b| b + 1)
}

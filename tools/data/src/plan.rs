//! What a dataset is made of, independent of how many machines build it:
//! blocks of procedural objects (a count and the categories they cycle
//! through), the meshes after them, the seeded splits, and the named recipes
//! that pin a published dataset (`v1`: the shipped weights' 242 objects).
//!
//! Every object `i` is a pure function of (seed, i, config): its primitives
//! come from `Rng::new(seed, 0xC0FFEE + i)` and its pipeline from stream `i`,
//! so any partition of the indices into shards builds the same files
//! ([`Shard`]), and `merge` writes the manifest the unsharded run writes.

use crate::objects::{CATEGORIES, V1_CATEGORIES};
use crate::rng::Rng;
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

/// Procedural objects that cycle through `categories`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Block {
    /// Objects in the block.
    pub count: usize,
    /// Categories, cycled in order from the block's first object.
    pub categories: Vec<String>,
}

/// The objects of a dataset, in index order: the blocks, then the meshes
/// (which belong to the last block's split).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Recipe name, or `custom`.
    pub recipe: String,
    /// Procedural blocks.
    pub blocks: Vec<Block>,
    /// Views per object.
    pub views: usize,
    /// Seed of everything.
    pub seed: u64,
    /// Mesh files added after the procedural objects.
    pub meshes: Vec<String>,
}

impl Plan {
    /// A named recipe:
    /// - `v1`: 242 objects of the 11 v1 categories, 4 views, seed 2026 (the
    ///   dataset of the shipped `weights/default`, test split included);
    /// - `v2`: v1's 242 objects unchanged (same ids, files and splits), then
    ///   1,260 more cycling through every category, split on their own.
    pub fn recipe(name: &str) -> Result<Self> {
        let v1 = Block { count: 242, categories: V1_CATEGORIES.iter().map(|c| c.to_string()).collect() };
        let all = Block { count: 1260, categories: CATEGORIES.iter().map(|c| c.to_string()).collect() };
        let blocks = match name {
            "v1" => vec![v1],
            "v2" => vec![v1, all],
            other => bail!("unknown recipe {other:?}; known: v1, v2"),
        };
        Ok(Self { recipe: name.into(), blocks, views: 4, seed: 2026, meshes: Vec::new() })
    }

    /// Procedural objects.
    pub fn n_procedural(&self) -> usize {
        self.blocks.iter().map(|b| b.count).sum()
    }

    /// All objects (procedural + meshes).
    pub fn total(&self) -> usize {
        self.n_procedural() + self.meshes.len()
    }

    /// Category of procedural object `i` (`None` for a mesh or out of range).
    pub fn category(&self, i: usize) -> Option<&str> {
        let mut start = 0;
        for b in &self.blocks {
            if i < start + b.count {
                return b.categories.get((i - start) % b.categories.len().max(1)).map(|s| s.as_str());
            }
            start += b.count;
        }
        None
    }

    /// Block whose split object `i` belongs to (meshes: the last block).
    pub fn block_of(&self, i: usize) -> usize {
        let mut start = 0;
        for (k, b) in self.blocks.iter().enumerate() {
            if i < start + b.count {
                return k;
            }
            start += b.count;
        }
        self.blocks.len().saturating_sub(1)
    }

    /// Checks the plan can be built; the message names the problem.
    pub fn validate(&self) -> Result<()> {
        if self.total() == 0 {
            bail!("nothing to generate: no procedural objects and no meshes");
        }
        for b in &self.blocks {
            if b.count > 0 && b.categories.is_empty() {
                bail!("a block of {} objects has no categories", b.count);
            }
            for c in &b.categories {
                if !CATEGORIES.contains(&c.as_str()) {
                    bail!("unknown category {c:?}; known: {}", CATEGORIES.join(", "));
                }
            }
        }
        Ok(())
    }

    /// Object id of index `i`.
    pub fn id(i: usize) -> String {
        format!("obj_{i:05}")
    }

    /// Seeded 80 / 10 / 10 splits by object, block by block (block `k`
    /// shuffled by `Rng::new(seed, 0x5B117 + k)`; for one block this is the
    /// v1 rule, so v1's splits are kept inside v2). Returns sorted
    /// (train, val, test).
    pub fn splits(&self, ids: &[String]) -> (Vec<String>, Vec<String>, Vec<String>) {
        let (mut train, mut val, mut test) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..self.blocks.len().max(1) {
            let mut b: Vec<String> = ids.iter().filter(|id| id_index(id).is_some_and(|i| self.block_of(i) == k)).cloned().collect();
            Rng::new(self.seed, 0x5B117 + k as u64).shuffle(&mut b);
            let n_val = (b.len() as f32 * 0.1).round() as usize;
            test.extend_from_slice(&b[..n_val]);
            val.extend_from_slice(&b[n_val..2 * n_val]);
            train.extend_from_slice(&b[2 * n_val..]);
        }
        train.sort();
        val.sort();
        test.sort();
        (train, val, test)
    }
}

/// Index of an `obj_XXXXX` id.
pub fn id_index(id: &str) -> Option<usize> {
    id.strip_prefix("obj_")?.parse().ok()
}

/// One machine's part of a dataset: the objects `i` with `i % count == index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Parses `i/n` (0-based: `0/4` … `3/4`).
    pub fn parse(s: &str) -> Result<Self> {
        let (a, b) = s.split_once('/').with_context(|| format!("--shard {s:?}: expected i/n, e.g. 0/8"))?;
        let index: usize = a.trim().parse().with_context(|| format!("--shard {s:?}: i is not an integer"))?;
        let count: usize = b.trim().parse().with_context(|| format!("--shard {s:?}: n is not an integer"))?;
        if count == 0 || index >= count {
            bail!("--shard {s:?}: need 0 ≤ i < n (shards are numbered from 0)");
        }
        Ok(Self { index, count })
    }

    /// Whether object `i` is this shard's.
    pub fn owns(&self, i: usize) -> bool {
        i % self.count == self.index
    }

    /// File of this shard's summaries, relative to the dataset root.
    pub fn file_name(&self) -> String {
        format!("shards/shard-{:04}-of-{:04}.json", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn v1_keeps_its_categories_and_v2_extends_it() {
        let v1 = Plan::recipe("v1").unwrap();
        let v2 = Plan::recipe("v2").unwrap();
        assert_eq!(v1.total(), 242);
        assert!(v2.total() >= 1500, "{}", v2.total());
        for i in 0..242 {
            assert_eq!(v1.category(i), v2.category(i));
            assert_eq!(v1.category(i), Some(V1_CATEGORIES[i % 11]));
        }
        assert_eq!(v2.category(242), Some(CATEGORIES[0]));
        assert_eq!(v1.category(242), None);
        let ids: Vec<String> = (0..v2.total()).map(Plan::id).collect();
        let (tr1, va1, te1) = v1.splits(&ids[..242]);
        let (tr2, va2, te2) = v2.splits(&ids);
        assert_eq!((te1.len(), va1.len(), tr1.len()), (24, 24, 194));
        for id in &te1 {
            assert!(te2.contains(id), "v1 test object {id} left v2's test split");
        }
        for id in &va1 {
            assert!(va2.contains(id));
        }
        assert!(tr1.iter().all(|id| tr2.contains(id)));
        assert_eq!(tr2.len() + va2.len() + te2.len(), ids.len());
        assert!(Plan::recipe("v9").is_err());
    }

    #[test]
    fn shards_partition_the_objects() {
        assert!(Shard::parse("2/2").is_err());
        assert!(Shard::parse("1/0").is_err());
        assert!(Shard::parse("x/3").is_err());
        let n = 5;
        let shards: Vec<Shard> = (0..n).map(|k| Shard::parse(&format!("{k}/{n}")).unwrap()).collect();
        for i in 0..103 {
            assert_eq!(shards.iter().filter(|s| s.owns(i)).count(), 1);
        }
    }
}

//! Which CPU each loop goes on: the CPUs the launcher may use (`--cpus`, or every CPU it may run
//! on) and the rule that places the pairs' plant and controller loops on them.

use std::fmt;

/// The CPU numbers `--cpus` names, in its order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CpuList(pub Vec<usize>);

/// Parses `--cpus`: CPU numbers separated by commas (`2,3`), each once.
pub fn parse_cpu_list(text: &str) -> Result<CpuList, String> {
    let mut cpus = Vec::new();
    for word in text.split(',').map(str::trim) {
        let cpu = word
            .parse::<usize>()
            .map_err(|_| format!("{word:?} is not a CPU number: give CPU numbers separated by commas, e.g. 2,3"))?;
        if cpus.contains(&cpu) {
            return Err(format!("cpu {cpu} is named twice: name each CPU once"));
        }
        cpus.push(cpu);
    }
    Ok(CpuList(cpus))
}

/// Why `--cpus` was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CpusRefused {
    /// The first CPU named that this process may not run on.
    pub cpu: usize,
    /// The CPUs it may run on.
    pub allowed: Vec<usize>,
}

impl fmt::Display for CpusRefused {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let allowed: Vec<String> = self.allowed.iter().map(ToString::to_string).collect();
        write!(f, "--cpus names cpu {}, which this process may not run on: allowed {}", self.cpu, allowed.join(","))
    }
}

/// Where the loops of `pairs` local pairs go.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Placement {
    /// The CPUs loops are placed on, in the order slots use them (never empty).
    cpus: Vec<usize>,
    pairs: usize,
    lockstep: bool,
}

impl Placement {
    /// The placement of `pairs` pairs on `chosen` CPUs (`--cpus`), or on every allowed one;
    /// refused if `chosen` names a CPU not in `allowed`.
    pub fn new(chosen: Option<&[usize]>, allowed: &[usize], pairs: usize, lockstep: bool) -> Result<Self, CpusRefused> {
        let cpus = match chosen {
            Some(list) => {
                if let Some(&cpu) = list.iter().find(|c| !allowed.contains(c)) {
                    return Err(CpusRefused { cpu, allowed: allowed.to_vec() });
                }
                list.to_vec()
            }
            None => allowed.to_vec(),
        };
        let cpus = if cpus.is_empty() { vec![0] } else { cpus };
        Ok(Self { cpus, pairs, lockstep })
    }

    /// How many CPUs the loops are placed on.
    pub fn cpu_count(&self) -> usize {
        self.cpus.len()
    }

    /// The CPUs of pair `i`'s plant and controller loops. Pair i's plant on the (2i)th CPU and
    /// its controller on the (2i + 1)th while every loop has a CPU of its own. Beyond that, in
    /// real time the same slots go round the CPUs (`main` warns); in lockstep both of pair i's
    /// processes go on the ith CPU, modulo the CPUs, and hand it to each other by yielding
    /// (`wait::place`). Only one of a lockstep pair's processes has work at a time, so a pair is
    /// one CPU's worth of work; spread over two CPUs as in real time, two pairs on two CPUs put
    /// both plants, the long half of a step, on one CPU and ran no faster than one pair
    /// (docs/performance.md, "Lockstep pairs that share CPUs").
    pub fn loop_cpus(&self, i: usize) -> (usize, usize) {
        let (plant, controller) = slots(i, self.pairs, self.cpus.len(), self.lockstep);
        (self.cpus[plant], self.cpus[controller])
    }

    /// Loops placed on `cpu`.
    pub fn loops_on(&self, cpu: usize) -> usize {
        (0..self.pairs)
            .map(|i| self.loop_cpus(i))
            .map(|(plant, controller)| usize::from(plant == cpu) + usize::from(controller == cpu))
            .sum()
    }

    /// The CPUs that carry a loop, in order of first use, each once.
    pub fn used_cpus(&self) -> Vec<usize> {
        let mut out: Vec<usize> = Vec::new();
        for (plant, controller) in (0..self.pairs).map(|i| self.loop_cpus(i)) {
            for cpu in [plant, controller] {
                if !out.contains(&cpu) {
                    out.push(cpu);
                }
            }
        }
        out
    }
}

/// [`Placement::loop_cpus`] as slots `0 .. cpus`.
fn slots(i: usize, pairs: usize, cpus: usize, lockstep: bool) -> (usize, usize) {
    if 2 * pairs <= cpus || !lockstep { ((2 * i) % cpus, (2 * i + 1) % cpus) } else { (i % cpus, i % cpus) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on(cpus: usize, pairs: usize, lockstep: bool) -> Placement {
        Placement::new(None, &(0..cpus).collect::<Vec<_>>(), pairs, lockstep).unwrap()
    }

    #[test]
    fn two_pairs_on_two_cpus_put_two_loops_on_each_cpu() {
        for lockstep in [false, true] {
            assert_eq!((on(2, 1, lockstep).loops_on(0), on(2, 1, lockstep).loops_on(1)), (1, 1));
            assert_eq!((on(2, 2, lockstep).loops_on(0), on(2, 2, lockstep).loops_on(1)), (2, 2));
            assert_eq!((on(1, 1, lockstep).loops_on(0), on(4, 2, lockstep).loops_on(3)), (2, 1));
        }
    }

    #[test]
    fn lockstep_pairs_beyond_a_cpu_each_put_each_pair_on_one_cpu() {
        // One loop per CPU: the same slots in both modes.
        assert_eq!((on(4, 2, true).loop_cpus(1), on(4, 2, false).loop_cpus(1)), ((2, 3), (2, 3)));
        // Two pairs on two CPUs: real time keeps both plants on CPU 0, lockstep a pair on each.
        assert_eq!((on(2, 2, false).loop_cpus(0), on(2, 2, false).loop_cpus(1)), ((0, 1), (0, 1)));
        assert_eq!((on(2, 2, true).loop_cpus(0), on(2, 2, true).loop_cpus(1)), ((0, 0), (1, 1)));
        let four = on(2, 4, true);
        for cpu in 0..2 {
            let plants = (0..4).filter(|&i| four.loop_cpus(i).0 == cpu).count();
            assert_eq!((plants, four.loops_on(cpu)), (2, 4), "cpu {cpu}");
        }
    }

    #[test]
    fn chosen_cpus_are_used_in_their_order_and_only_allowed_ones_are_taken() {
        let allowed = [0, 1, 2, 3];
        let placement = Placement::new(Some(&[3, 1]), &allowed, 1, false).unwrap();
        assert_eq!((placement.loop_cpus(0), placement.cpu_count()), ((3, 1), 2));
        let lone = Placement::new(Some(&[2]), &allowed, 1, true).unwrap();
        assert_eq!((lone.loop_cpus(0), lone.loops_on(2)), ((2, 2), 2));
        let refused = Placement::new(Some(&[1, 7]), &allowed, 1, false).unwrap_err();
        assert_eq!(refused.to_string(), "--cpus names cpu 7, which this process may not run on: allowed 0,1,2,3");
        // A process confined to CPUs 2 and 3 (taskset) places its loops there, not on 0 and 1.
        assert_eq!(Placement::new(None, &[2, 3], 1, false).unwrap().loop_cpus(0), (2, 3));
    }

    #[test]
    fn the_used_cpus_are_those_the_loops_are_pinned_to_each_once() {
        assert_eq!(on(2, 1, false).used_cpus(), [0, 1]);
        assert_eq!(on(2, 2, false).used_cpus(), [0, 1], "two pairs on two CPUs share them");
        assert_eq!(on(8, 2, false).used_cpus(), [0, 1, 2, 3]);
        assert_eq!(on(1, 1, false).used_cpus(), [0]);
        assert_eq!(on(4, 3, false).used_cpus(), [0, 1, 2, 3]);
    }

    #[test]
    fn a_cpu_list_is_numbers_separated_by_commas_each_once() {
        assert_eq!(parse_cpu_list("2,3"), Ok(CpuList(vec![2, 3])));
        assert_eq!(parse_cpu_list(" 5 "), Ok(CpuList(vec![5])));
        assert!(parse_cpu_list("1,x").unwrap_err().contains("\"x\" is not a CPU number"));
        assert!(parse_cpu_list("").unwrap_err().contains("is not a CPU number"));
        assert_eq!(parse_cpu_list("1,1").unwrap_err(), "cpu 1 is named twice: name each CPU once");
    }
}

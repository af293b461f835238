//! Work items on several threads with the results handed over in item order, as they finish,
//! holding at most a window of results ahead of the next one due: what lets a sweep stream
//! `results.jsonl` in run order (the same bytes whatever the thread count) with memory bounded
//! however many runs there are. Reusable for any per-item job (tune's evaluations).

use super::error::CliError;
use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::sync::{Condvar, Mutex};

/// Results handed out ahead of the next one due, per thread: a thread waits rather than run
/// further ahead (a slow item holds back at most this many finished ones per thread).
const AHEAD_PER_THREAD: usize = 64;

struct State<T> {
    /// Next position of `items` to hand to a thread.
    next: usize,
    /// Next position due to the sink.
    due: usize,
    done: BTreeMap<usize, T>,
    /// The sink failed or a worker panicked: everyone stops.
    stop: bool,
    panicked: Option<usize>,
}

/// Runs `work(item)` for every item on `threads` threads and calls `sink(item, result)` on the
/// calling thread in the items' order, as soon as each is next. Stops at the sink's first
/// error (items in progress finish, nothing new starts) and returns it.
pub fn run_ordered<T: Send>(
    items: &[usize],
    threads: usize,
    work: impl Fn(usize) -> T + Sync,
    sink: impl FnMut(usize, T) -> Result<(), CliError>,
) -> Result<(), CliError> {
    run_ordered_stream(
        items,
        threads,
        |next, put| {
            while let Some((pos, item)) = next() {
                put(pos, work(item));
            }
        },
        sink,
    )
}

/// [`run_ordered`] for work that takes its items as a stream (a batch of walks that refills
/// its lanes as walks end, `biped_core::batch`): each thread calls `work(next, put)`, where
/// `next()` hands out `(position, item)` until there is nothing it may start now and
/// `put(position, result)` gives back a result, in any order. `next()` says `None` rather than
/// wait when the thread is a window ahead of the sink, so a thread never blocks on a result
/// it holds itself: `work` finishes what it has, returns, and is called again once there is
/// room.
pub fn run_ordered_stream<T: Send>(
    items: &[usize],
    threads: usize,
    work: impl Fn(&mut dyn FnMut() -> Option<(usize, usize)>, &mut dyn FnMut(usize, T)) + Sync,
    mut sink: impl FnMut(usize, T) -> Result<(), CliError>,
) -> Result<(), CliError> {
    let window = threads.max(1) * AHEAD_PER_THREAD;
    let state = Mutex::new(State {
        next: 0,
        due: 0,
        done: BTreeMap::new(),
        stop: false,
        panicked: None,
    });
    let changed = Condvar::new();
    let lock = || state.lock().unwrap_or_else(|p| p.into_inner());
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| loop {
                {
                    let mut s = lock();
                    while !s.stop && s.next < items.len() && s.next >= s.due + window {
                        s = changed.wait(s).unwrap_or_else(|p| p.into_inner());
                    }
                    if s.stop || s.next >= items.len() {
                        return;
                    }
                }
                // Positions this thread has taken and not given back, and the last it took
                // (the item a panic is reported against).
                let taken = RefCell::new(Vec::new());
                let last = Cell::new(None);
                let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    work(
                        &mut || {
                            let mut s = lock();
                            if s.stop || s.next >= items.len() || s.next >= s.due + window {
                                return None;
                            }
                            s.next += 1;
                            let pos = s.next - 1;
                            taken.borrow_mut().push(pos);
                            last.set(Some(pos));
                            Some((pos, items[pos]))
                        },
                        &mut |pos, r| {
                            taken.borrow_mut().retain(|&p| p != pos);
                            lock().done.insert(pos, r);
                            changed.notify_all();
                        },
                    )
                }));
                // A panic, or work that returned with results it never gave back: either way
                // the sink would wait for them forever.
                let unfinished = !taken.borrow().is_empty();
                if out.is_err() || unfinished {
                    let lost = taken.borrow().iter().min().copied().or(last.get());
                    let mut s = lock();
                    s.stop = true;
                    s.panicked.get_or_insert(lost.map_or(0, |p| items[p]));
                    changed.notify_all();
                    return;
                }
            });
        }
        let result = (|| {
            for pos in 0..items.len() {
                let r = {
                    let mut s = lock();
                    loop {
                        if let Some(r) = s.done.remove(&pos) {
                            s.due = pos + 1;
                            changed.notify_all();
                            break r;
                        }
                        if let Some(item) = s.panicked {
                            return Err(CliError::Internal { item });
                        }
                        s = changed.wait(s).unwrap_or_else(|p| p.into_inner());
                    }
                };
                sink(items[pos], r)?;
            }
            Ok(())
        })();
        if result.is_err() {
            lock().stop = true;
            changed.notify_all();
        }
        result
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_in_item_order_whatever_finishes_first() {
        let items: Vec<usize> = (0..500).collect();
        for threads in [1, 3, 8] {
            let mut got = Vec::new();
            run_ordered(
                &items,
                threads,
                |i| {
                    // Uneven work: later items often finish first.
                    std::thread::sleep(std::time::Duration::from_micros(
                        ((i * 7919) % 13) as u64 * 50,
                    ));
                    i * 2
                },
                |i, r| {
                    got.push((i, r));
                    Ok(())
                },
            )
            .unwrap();
            assert_eq!(got, items.iter().map(|&i| (i, i * 2)).collect::<Vec<_>>());
        }
    }

    /// Work that holds several items at once (a batch of four lanes, refilled as each ends)
    /// and gives them back out of order still delivers them in order, past the window
    /// (`AHEAD_PER_THREAD` per thread) without waiting on an item it holds itself.
    #[test]
    fn streamed_work_comes_in_item_order_past_the_window() {
        let items: Vec<usize> = (0..700).map(|i| i * 3).collect();
        for threads in [1, 3] {
            let mut got = Vec::new();
            run_ordered_stream(
                &items,
                threads,
                |next, put| {
                    let mut lanes: Vec<(usize, usize)> = Vec::new();
                    loop {
                        while lanes.len() < 4 {
                            match next() {
                                Some(job) => lanes.push(job),
                                None => break,
                            }
                        }
                        // The newest lane ends first: the oldest is held longest.
                        let Some((pos, item)) = lanes.pop() else {
                            return;
                        };
                        put(pos, item + 1);
                    }
                },
                |i, r| {
                    got.push((i, r));
                    Ok(())
                },
            )
            .unwrap();
            assert_eq!(got, items.iter().map(|&i| (i, i + 1)).collect::<Vec<_>>());
        }
    }

    #[test]
    fn a_panic_or_a_result_never_given_back_is_an_internal_error() {
        let items: Vec<usize> = (0..50).collect();
        let e = run_ordered_stream(
            &items,
            2,
            |next, put| {
                while let Some((pos, item)) = next() {
                    assert!(item != 17, "a bug in item 17");
                    put(pos, item);
                }
            },
            |_, _: usize| Ok(()),
        )
        .unwrap_err();
        assert!(matches!(e, CliError::Internal { .. }), "{e}");
        let e = run_ordered_stream(
            &items,
            1,
            |next, put| {
                while let Some((pos, item)) = next() {
                    if item != 9 {
                        put(pos, item);
                    }
                }
            },
            |_, _: usize| Ok(()),
        )
        .unwrap_err();
        assert!(matches!(e, CliError::Internal { item: 9 }), "{e}");
    }

    #[test]
    fn the_sinks_error_stops_the_work() {
        let items: Vec<usize> = (0..10_000).collect();
        let started = std::sync::atomic::AtomicUsize::new(0);
        let e = run_ordered(
            &items,
            2,
            |i| {
                started.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                i
            },
            |i, _| {
                if i == 10 {
                    Err(CliError::Usage("stop"))
                } else {
                    Ok(())
                }
            },
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "stop");
        assert!(started.into_inner() < 10 + 2 * 2 * AHEAD_PER_THREAD);
    }
}

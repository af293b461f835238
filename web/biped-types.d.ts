// Generated from src/app/api.rs by `cargo test --lib dts` (BIPED_UPDATE_DTS=1 rewrites it); do not edit.
// The answers of window.biped; the functions are declared in web/biped.d.ts.

import type { CompareInfo } from './biped';

export type CommandInfo = { 
/**
 * Its name for `window.biped.command(name)`.
 */
name: string, 
/**
 * The button's text now.
 */
label: string, 
/**
 * Its keys as printed, if any.
 */
keys: string | null, 
/**
 * What it does.
 */
description: string, 
/**
 * Whether it can be done now.
 */
enabled: boolean, };

export type NoticeInfo = { 
/**
 * The part of the link concerned ("" for the link as a whole).
 */
key: string, 
/**
 * What was wrong, in one line.
 */
message: string, };

export type MessageInfo = { 
/**
 * Its text.
 */
text: string, 
/**
 * `"info"` or `"warn"`.
 */
level: string, 
/**
 * Seconds since it came.
 */
age_s: number, };

export type EventInfo = { "kind": "set", 
/**
 * When, s.
 */
time: number, 
/**
 * The registry key.
 */
key: string, 
/**
 * The new value.
 */
value: number, 
/**
 * The event as the link writes it.
 */
text: string, } | { "kind": "push", 
/**
 * When, s.
 */
time: number, 
/**
 * Impulse, N·s.
 */
impulse: [number, number], 
/**
 * Over, s.
 */
duration: number, 
/**
 * The event as the link writes it.
 */
text: string, };

export type State = { 
/**
 * Simulated time of the newest sample, s.
 */
time_s: number, 
/**
 * Touchdowns so far.
 */
steps: number, 
/**
 * The walker fell.
 */
fell: boolean, 
/**
 * Why, if it fell.
 */
fall_reason: string | null, 
/**
 * The renderer (`webgpu`, `webgl2`, `vulkan`, …).
 */
backend: string, 
/**
 * Why that renderer.
 */
backend_reason: string, 
/**
 * Trace hash of the newest sample, hex.
 */
trace_hash: string, 
/**
 * Stopped at the link's stop time.
 */
at_until: boolean, 
/**
 * Playing.
 */
playing: boolean, 
/**
 * Requested speed, × real time.
 */
speed: number, 
/**
 * Achieved speed, × real time.
 */
achieved_speed: number, 
/**
 * The requested speed cannot be held.
 */
lagging: boolean, 
/**
 * A reset-only parameter changed.
 */
pending_reset: boolean, 
/**
 * MSM speed of the last step, m/s.
 */
msm_speed_last: number | null, 
/**
 * The run's fragment (with `a=` when a run is pinned).
 */
preset: string, 
/**
 * The address bar's fragment.
 */
address_bar: string, 
/**
 * There is an edit to undo.
 */
can_undo: boolean, 
/**
 * There is an edit to redo.
 */
can_redo: boolean, 
/**
 * The open link's notices.
 */
notices: Array<NoticeInfo>, 
/**
 * The newest status-line messages (oldest first).
 */
messages: Array<MessageInfo>, 
/**
 * A CSV export's progress, 0 … 1.
 */
exporting: number | null, 
/**
 * A video recording is wanted (Record, `record(true)`).
 */
video_recording: boolean, 
/**
 * The page's recorder is recording: the video's bytes so far.
 */
video_bytes: number | null, 
/**
 * The size of the last video saved, bytes.
 */
video_saved_bytes: number | null, 
/**
 * Mean time between frames, ms.
 */
frame_ms: number, 
/**
 * Mean time of the app's own work per frame, ms.
 */
update_ms: number, 
/**
 * The same, of the last frame, ms.
 */
update_ms_last: number, 
/**
 * Frames drawn.
 */
frames: bigint, 
/**
 * The first frame was drawn.
 */
ready: boolean, 
/**
 * Samples recorded for the CSV.
 */
recorded_samples: number, 
/**
 * Time of the sample shown, s.
 */
view_time_s: number, 
/**
 * Trace hash of the sample shown, hex.
 */
view_trace_hash: string, 
/**
 * A past sample is shown.
 */
scrubbed: boolean, 
/**
 * The run's events.
 */
events: Array<EventInfo>, 
/**
 * The A/B table over the runs' common time, when a run is pinned.
 */
compare: CompareInfo | null, 
/**
 * Run A's fragment.
 */
pinned: string | null, 
/**
 * Run A reached its stop time.
 */
pinned_done: boolean | null, 
/**
 * The mouse pulls the walker.
 */
pulling: boolean, 
/**
 * When an edit forked the run, s.
 */
forked_at_s: number | null, 
/**
 * Live edits are recorded as timed events (else they are the run's own values).
 */
record_events: boolean, 
/**
 * Fork was chosen at the time shown: the next edit there is an event of a new run B.
 */
fork_armed: boolean, 
/**
 * The walk shown took a live edit: its link starts with the new value (Reset replays it).
 */
live_edited: boolean, 
/**
 * The walk is being re-simulated to a past time after an edit there.
 */
replaying: boolean, 
/**
 * Time of the last seek, ms.
 */
seek_ms: number, 
/**
 * Keyframes of the timeline.
 */
keyframes: number, 
/**
 * Bytes of keyframes and plot buffers.
 */
history_bytes: number, 
/**
 * Bytes of the recording.
 */
recording_bytes: number, 
/**
 * Where the torso's COM was drawn, CSS px.
 */
torso_px: [number, number] | null, 
/**
 * The theme the last frame was drawn in: `light` or `dark`.
 */
theme: string, 
/**
 * The theme chosen (`biped.theme()`, the toolbar's Theme): `system`, `light` or `dark`.
 */
theme_choice: string, 
/**
 * The system's theme as the last frame saw it (`prefers-color-scheme` in the browser),
 * `light` or `dark`; null where the system does not say (X11).
 */
system_theme: string | null, };

export type MapCell = { 
/**
 * Its index.
 */
index: number, 
/**
 * Its index along each axis.
 */
cell_index: Array<number>, 
/**
 * The axes' values (a number, or a text for a list axis of words).
 */
axes: Record<string, number | string | boolean>, 
/**
 * Every run of the cell is in.
 */
complete: boolean, 
/**
 * Runs of the cell.
 */
runs: number, 
/**
 * Share of its runs that walked within tolerance.
 */
success: number | null, 
/**
 * Every map metric of the cell.
 */
metrics: { [key in string]?: number | null }, 
/**
 * Falls among its runs.
 */
falls: number | null, 
/**
 * The link of its first run.
 */
link: string | null, 
/**
 * Trace hash of its first run.
 */
trace_hash: string | null, 
/**
 * Where it was drawn: x, y, width, height (points).
 */
rect: [number, number, number, number] | null, };

export type MapState = { 
/**
 * The window is open.
 */
open: boolean, 
/**
 * Runs done.
 */
done: number, 
/**
 * Runs of the map.
 */
total: number, 
/**
 * The cells.
 */
cells: Array<MapCell>, 
/**
 * Runs are coming in.
 */
running: boolean, 
/**
 * Seconds the map took, once done.
 */
elapsed_s: number | null, 
/**
 * The sweep's fingerprint.
 */
fingerprint: string | null, 
/**
 * The sweep's definition.
 */
spec: Record<string, unknown> | null, 
/**
 * The metric coloured.
 */
metric: string, 
/**
 * Problems.
 */
notices: Array<string>, 
/**
 * Workers computing.
 */
workers: number, 
/**
 * The `map=` part of the link.
 */
link: string | null, 
/**
 * Where the preset being tuned is marked on the map (points), when it lies on it.
 */
marker: [number, number] | null, };

export type PushPhase = { 
/**
 * Phase of the step, 0 … 1.
 */
phase: number, 
/**
 * When the pushes start, s.
 */
time_s: number, 
/**
 * Largest forward push survived, N·s.
 */
max_forward_ns: number, 
/**
 * Largest backward push survived, N·s.
 */
max_backward_ns: number, 
/**
 * Steps to recover, the larger of the two.
 */
steps_to_recover: number, 
/**
 * Steps to recover after the forward push.
 */
steps_to_recover_forward: number, 
/**
 * Steps to recover after the backward push.
 */
steps_to_recover_backward: number, 
/**
 * The link of the forward push survived.
 */
link_forward: string, 
/**
 * The link of the backward push survived.
 */
link_backward: string, };

export type PushState = { 
/**
 * Searches done.
 */
done: number, 
/**
 * Searches of the test.
 */
total: number, 
/**
 * Searches are running.
 */
running: boolean, 
/**
 * Seconds the test has taken (it stops with the test).
 */
elapsed_s: number, 
/**
 * The link tested.
 */
link: string | null, 
/**
 * The walker's mass, kg.
 */
mass_kg: number | null, 
/**
 * The test's settings.
 */
options: Record<string, number> | null, 
/**
 * The phases whose two searches are in.
 */
phases: Array<PushPhase>, 
/**
 * Problems.
 */
notices: Array<string>, 
/**
 * The chart on the page: x0, y0, x1, y1 (points).
 */
rect: [number, number, number, number] | null, };

export type TuneGeneration = { 
/**
 * The generation (0 = the start).
 */
generation: number, 
/**
 * Evaluations of search candidates so far.
 */
evaluations: number, 
/**
 * Best training score so far.
 */
best_score: number, 
/**
 * This generation's best.
 */
generation_best: number, 
/**
 * This generation's mean.
 */
generation_mean: number, };

export type TuneState = { 
/**
 * The window is open.
 */
open: boolean, 
/**
 * A search is going on (not stopped, not done).
 */
running: boolean, 
/**
 * A stopped search can resume.
 */
paused: boolean, 
/**
 * The search is done (its budget spent and the best checked on both splits).
 */
done: boolean, 
/**
 * The optimiser's generations told so far.
 */
generation: number, 
/**
 * Evaluations of search candidates told.
 */
evaluations: number, 
/**
 * Every evaluation told (the start and the final check of the best included).
 */
evaluations_total: number, 
/**
 * The budget (search candidates).
 */
budget: number, 
/**
 * Walks of the generation being evaluated: done, total.
 */
walks_done: number, 
/**
 * Walks of the generation being evaluated.
 */
walks_total: number, 
/**
 * The start's training score.
 */
start_score: number | null, 
/**
 * The best training score.
 */
best_score: number | null, 
/**
 * The start's held-out score.
 */
heldout_start_score: number | null, 
/**
 * The best's held-out score (once the search is done).
 */
heldout_best_score: number | null, 
/**
 * The best evaluation's index.
 */
best_index: number | null, 
/**
 * The best's share-link fragment (what Adopt opens).
 */
best_link: string | null, 
/**
 * The search's own link (`tune=`): it reproduces the search.
 */
tune_link: string | null, 
/**
 * The search's text (the `tune=` part).
 */
spec: string | null, 
/**
 * Best so far, generation's best and mean, per generation.
 */
history: Array<TuneGeneration>, 
/**
 * Seconds the search has taken (its clock stops with it).
 */
elapsed_s: number, 
/**
 * Problems: a refused spec, failed walks or workers.
 */
notices: Array<string>, 
/**
 * The convergence chart on the page: x0, y0, x1, y1 (points).
 */
rect: [number, number, number, number] | null, };

export type FixedPointInfo = { 
/**
 * Its MSM speed, m/s.
 */
msm_speed_mps: number, 
/**
 * The largest |multiplier|.
 */
spectral_radius: number, 
/**
 * Newton reached its tolerance.
 */
exact: boolean, };

export type ReturnMapState = { 
/**
 * `[v_n, v_{n+1}]`, newest last.
 */
pairs: Array<[number, number]>, 
/**
 * The fixed point, when found.
 */
fixed_point: FixedPointInfo | null, 
/**
 * `computing`, `found`, `rough`, `none` or `unknown`.
 */
status: string, 
/**
 * Why there is none.
 */
note: string | null, 
/**
 * The link the fixed point is of.
 */
preset: string, 
/**
 * The plot on the page: x0, y0, x1, y1 (points).
 */
rect: [number, number, number, number] | null, };

export type LibraryRun = { 
/**
 * Its index (for `library_show`, `library_open`, `library_remove`).
 */
index: number, 
/**
 * Its name.
 */
name: string, 
/**
 * Its link fragment.
 */
link: string, 
/**
 * Shown: a ghost, curves and a column.
 */
shown: boolean, 
/**
 * Simulated to its stop time (when shown).
 */
done: boolean | null, };

export type LibraryRow = { 
/**
 * The summary field.
 */
key: string, 
/**
 * What it is.
 */
label: string, 
/**
 * Its unit.
 */
unit: string, 
/**
 * The current run's value, then each shown run's (in `columns` order).
 */
values: Array<number | boolean | null>, };

export type LibraryState = { 
/**
 * Every kept run.
 */
runs: Array<LibraryRun>, 
/**
 * The table's columns: "this run", then the shown runs' names.
 */
columns: Array<string>, 
/**
 * The window every column covers: from t = 0 to this time, s (null with nothing shown).
 */
window_s: number | null, 
/**
 * The rows.
 */
rows: Array<LibraryRow>, };

export type RectInfo = { 
/**
 * Left.
 */
x: number, 
/**
 * Top.
 */
y: number, 
/**
 * Width.
 */
w: number, 
/**
 * Height.
 */
h: number, };

export type ParamRects = { 
/**
 * Its slider.
 */
slider: RectInfo, 
/**
 * Its value field.
 */
value: RectInfo, };

export type PlotInfo = { 
/**
 * `torso`, `hip`, `fy`, `fx`, `tau`.
 */
id: string, 
/**
 * The value axis' name, with its unit.
 */
y_label: string, 
/**
 * The data area.
 */
frame: RectInfo, 
/**
 * The whole plot, axes included.
 */
rect: RectInfo, 
/**
 * Shown time range, s.
 */
x_range: [number, number], 
/**
 * Shown value range.
 */
y_range: [number, number], 
/**
 * Labels on the value axis, bottom to top.
 */
y_ticks: Array<string>, 
/**
 * Labels on the time axis (the lowest plot only).
 */
x_ticks: Array<string>, 
/**
 * The value range follows the data.
 */
auto_y: boolean, };

export type LayoutInfo = { 
/**
 * The window.
 */
screen: RectInfo, 
/**
 * Physical pixels per point.
 */
pixels_per_point: number, 
/**
 * The narrow layout (parameters in a drawer).
 */
narrow: boolean, 
/**
 * The drawer is open.
 */
drawer_open: boolean, 
/**
 * The help overlay is shown.
 */
help: boolean, 
/**
 * The shortcut sheet is shown.
 */
shortcuts: boolean, 
/**
 * Named regions: `toolbar`, `timeline`, `status`, `params`, `scene`, `phase`, `plots`,
 * `message`, `fall banner`, …
 */
regions: { [key in string]?: RectInfo }, 
/**
 * Every parameter's controls, by key.
 */
params: { [key in string]?: ParamRects }, 
/**
 * The plots, top to bottom.
 */
plots: Array<PlotInfo>, };

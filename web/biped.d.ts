// The page's JS API, `window.biped` (implemented in web/main.js). Most calls answer JSON
// strings: their parsed types are generated from the Rust structs in src/app/api.rs into
// ./biped-types.d.ts (a test fails when that file is stale). `tsc -p tests/web` checks web/main.js
// and the browser tests against these declarations (scripts/test.sh runs it).

import type {
  CommandInfo,
  EventInfo,
  LayoutInfo,
  LibraryState,
  MapState,
  PushState,
  ReturnMapState,
  State,
  TuneState,
} from './biped-types';

export type * from './biped-types';

/** A JSON string whose parsed value is `T` (`JSON.parse(s) as T`). */
export type Json<T> = string & { readonly __json?: T };

/** One row of the A/B table. */
export interface CompareRow {
  key: string;
  label: string;
  unit: string;
  a: number | boolean | null;
  b: number | boolean | null;
  diff: number | null;
}

/** The A/B table of two runs' summaries (the same table `biped run --compare` prints). */
export interface Comparison {
  rows: CompareRow[];
  a_trace_hash: string;
  b_trace_hash: string;
}

/** The tuner's A/B table: both runs over their common time, from t = 0 to `window_s`. */
export interface CompareInfo extends Comparison {
  window_s: number;
}

/** The job pool's figures (benchmarks). */
export interface PoolStats {
  workers: number;
  compile_ms: number | null;
  instantiate_ms: number[];
  run_ms: number[];
  runs_ms: Record<string, number[]>;
}

/** Why the page could not start or stopped. */
export interface Failure {
  kind: 'load' | 'graphics' | 'panic';
  title: string;
  detail: string;
}

/** `window.biped`. Calls that change something answer "" or why they were refused. */
export interface Biped {
  /** True once the first frame has been drawn. */
  ready(): boolean;
  /** The app's state. */
  state(): Json<State>;
  /** Sets a parameter by key: "" or why it was refused. */
  set(key: string, value: string | number): string;
  /** Opens a share link or its fragment (its notices go to state().notices). */
  open(link: string): void;
  /** Simulation speed, × real time (0.1 … 10). */
  speed(x: number): void;
  /** Play (true, the default) or pause. */
  play(on?: boolean): void;
  /** Restart with the current parameters. */
  reset(): void;
  /** Runs a command by name; false for an unknown one. */
  command(name: string): boolean;
  /** Every command with its label, keys and description. */
  commands(): Json<CommandInfo[]>;
  /** The share link of what is loaded. */
  link(): string;
  /** The recorded trace in trace.csv columns, byte for byte. */
  csv(): Promise<string>;
  /** Starts "Download CSV". */
  downloadCsv(): void;
  /** Record a WebM video of the window (true) or stop and save it (false): 0 once recording, the file's size once saved. */
  record(on?: boolean): Promise<number>;
  /** Show or hide the live plots. */
  plots(on?: boolean): void;
  /** What the last frame drew. */
  layout(): LayoutInfo;
  /** Undo the last edit (the browser's Back); false when there is none. */
  undo(): boolean;
  /** Redo (the browser's Forward); false when there is none. */
  redo(): boolean;
  /** Show or hide the help overlay. */
  help(on?: boolean): void;
  /** Show or hide the keyboard shortcut sheet. */
  shortcuts(on?: boolean): void;
  /** The theme ('system', 'light', 'dark'; kept in this browser); "" or why not. */
  theme(name: 'system' | 'light' | 'dark' | string): string;
  /** Show or hide the parameters (the drawer on narrow screens). */
  params(on?: boolean): void;
  /** Shows the run at time t (s); returns how long the seek took, ms. */
  seek(t: number): number;
  /** The run's events. */
  events(): Json<EventInfo[]>;
  /** A push of ix, iy N·s over dur s (default 0.1) at the time viewed. */
  push(ix: number, iy: number, dur?: number): string;
  /** Record live edits as timed events (true) or make them the run's own values (false, the default). */
  record_events(on?: boolean): void;
  /** Fork at the time shown: the next edit there is an event of a new run B. */
  fork(on?: boolean): void;
  /** "Pin as A". */
  pin(): string;
  /** Drop run A. */
  unpin(): void;
  /** The run library and the table of its shown runs. */
  library(): Json<LibraryState>;
  /** Keeps the current run in the library (across reloads) as NAME. */
  library_add(name: string): string;
  /** Forgets run INDEX of the library. */
  library_remove(index: number): string;
  /** Shows or hides run INDEX of the library beside the current one. */
  library_show(index: number, on?: boolean): string;
  /** Opens run INDEX of the library as the current run. */
  library_open(index: number): string;
  /** The A/B table, or "null". */
  compare(): Json<CompareInfo | null>;
  /** Starts a robustness map from a sweep definition (JSON or an object). */
  map(spec: string | object): string;
  /** The map's state. */
  map_state(): Json<MapState>;
  /** Opens cell INDEX of the map in the main view. */
  map_open(index: number): string;
  /** The map's results.jsonl so far. */
  map_results(): string;
  /** The job pool's figures (null before the first job). */
  map_pool(): PoolStats | null;
  /** The job pool's figures (null before the first job). */
  job_pool(): PoolStats | null;
  /** The renderer for the next load ('webgpu', 'webgl2', 'auto'); reloads. "" or why not. */
  renderer(name: string): string;
  /** The renderer the page chose at start and why, or null before it chose. */
  renderer_choice(): { webgpu: boolean; reason: string } | null;
  /** Starts the push test with options (JSON or an object; any of biped push-recovery's). */
  push_test(options?: string | object): string;
  /** The push test's state. */
  push_state(): Json<PushState>;
  /** Opens the run of the largest push survived at PHASE, forward or backward. */
  push_open(phase: number, backward?: boolean): string;
  /** Starts an auto-tune from the run shown (the search's text, or a link with tune=). */
  tune(spec: string): string;
  /** The auto-tune's state. */
  tune_state(): Json<TuneState>;
  /** Stops the auto-tune. */
  tune_stop(): void;
  /** Resumes a stopped auto-tune. */
  tune_resume(): void;
  /** Makes evaluation INDEX (default: the best) the run's parameters, one undo step. */
  tune_adopt(index?: number): string;
  /** The evaluations so far, as biped tune --out writes evaluations.jsonl. */
  tune_evaluations(): string;
  /** The live return map's state. */
  return_map_state(): Json<ReturnMapState>;
  /** Did the app panic? */
  panicked(): boolean;
  /** Why the page could not start or stopped, or null. */
  failure(): Failure | null;
}

declare global {
  interface Window {
    biped: Biped;
    bipedStarted?: boolean;
    bipedShowError?: (title: string, detail?: string, hint?: string) => void;
  }
}

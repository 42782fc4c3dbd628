//! Recorders observe the simulation loop (they never steer it): the CSV
//! writer, where each documented column's value comes from in a frame (the
//! columns themselves are `auvtrack_core::columns`, `docs/model.md` §21),
//! the in-memory columns. The folders they write into are [`crate::folder`]'s.

use std::fs::File;
use std::io::{self, Write};
use std::path::Path;

use auvtrack_core::columns;
use auvtrack_core::{Sample, State, Telemetry};

pub use crate::simulation::Recorder;
use crate::simulation::{Frame, Layout};

/// Whether sample `k` is one of every `decimation` samples. Decimated
/// recorders also keep the last sample of a run (see [`Recorder::finish`]),
/// so a run that stops early still ends with its final row.
pub fn keep(k: u64, decimation: u32) -> bool {
    k % u64::from(decimation.max(1)) == 0
}

/// A CSV file of numbers: a header of names, then rows of `f64`, each
/// written in the shortest decimal that reads back to the same value
/// (`150.0`, `-0.19739555984988078`, `2.4e-5`; `NaN`, `inf`, `-inf`).
///
/// Numbers never contain a separator, a quote or a line break, so no field
/// is ever quoted and the writer puts the digits straight into its buffer
/// (the general `csv` writer scans every byte of every field for characters
/// to quote). Names must be plain too: [`CsvWriter::new`] refuses others.
///
/// Its cost is measured with callgrind on the paper run (the inclusive
/// cost of `CsvRecorder::record`, which writes `adrc.csv`):
///
/// ```text
/// valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.out \
///     target/release/auvtrack run paper --controller adrc --no-plots --quiet --out /tmp/x --force
/// callgrind_annotate --inclusive=yes /tmp/cg.out | grep CsvRecorder
/// ```
pub struct CsvWriter<W: Write> {
    out: W,
    /// `buffer[..len]` holds the bytes not yet written to `out` (written in
    /// blocks of about 64 KiB); the rest is room for one more row.
    buffer: Vec<u8>,
    len: usize,
    columns: usize,
    digits: zmij::Buffer,
}

/// Bytes gathered before they are written to the file.
const BLOCK: usize = 1 << 16;

/// The longest text of one number (`-2.2250738585072014e-308`) and its comma.
const MAX_FIELD: usize = 25;

impl CsvWriter<File> {
    /// Create the file at `path` and write the header `names`.
    pub fn create(path: &Path, names: &[&str]) -> io::Result<Self> {
        Self::new(File::create(path)?, names)
    }
}

impl<W: Write> CsvWriter<W> {
    /// A writer of rows of `names.len()` numbers into `out`, the header
    /// written first. A name holding a comma, a quote, a space or a line
    /// break is refused (it would need quoting).
    pub fn new(out: W, names: &[&str]) -> io::Result<Self> {
        let room = MAX_FIELD * names.len() + 1;
        let mut buffer = Vec::with_capacity(BLOCK + room);
        for (i, name) in names.iter().enumerate() {
            if !plain_column_name(name) {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!(
                        "CSV column name `{name}`: empty, or holds a character that needs quoting"
                    ),
                ));
            }
            if i > 0 {
                buffer.push(b',');
            }
            buffer.extend_from_slice(name.as_bytes());
        }
        buffer.push(b'\n');
        let len = buffer.len();
        // Rows are written into room allocated once: no growth, and every
        // field has at least `MAX_FIELD` bytes before the end.
        buffer.resize(len.max(BLOCK) + room, 0);
        Ok(Self {
            out,
            buffer,
            len,
            columns: names.len(),
            digits: zmij::Buffer::new(),
        })
    }

    /// Number of columns of the header.
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// Append one row. It must hold one number per column of the header.
    pub fn write_row(&mut self, row: &[f64]) -> io::Result<()> {
        if row.len() != self.columns {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "a CSV row of {} numbers under a header of {} columns",
                    row.len(),
                    self.columns
                ),
            ));
        }
        let mut at = self.len;
        for &value in row {
            at += put_number(&mut self.buffer[at..], &mut self.digits, value);
            self.buffer[at] = b',';
            at += 1;
        }
        if at > 0 {
            self.buffer[at - 1] = b'\n';
        }
        self.len = at;
        if self.len >= BLOCK {
            self.write_buffer()?;
        }
        Ok(())
    }

    fn write_buffer(&mut self) -> io::Result<()> {
        self.out.write_all(&self.buffer[..self.len])?;
        self.len = 0;
        Ok(())
    }

    /// Write buffered rows to the file and flush it.
    pub fn flush(&mut self) -> io::Result<()> {
        self.write_buffer()?;
        self.out.flush()
    }
}

/// Write the shortest decimal that reads back to `value` at the start of
/// `room` (at least [`MAX_FIELD`] bytes) and return its length,
/// spelled as the `ryu` crate spells it (the form of every CSV auvtrack
/// has written): `1e300`, `2.4e-5`, `-0.0`, `NaN`, `inf`, `-inf`.
///
/// zmij finds the same shortest digits as ryu at a lower cost (the
/// performance notes have the measurement); it writes positive exponents
/// (only numbers of magnitude ≥ 1e16 get one) with a `+`, which is dropped
/// here.
#[inline]
fn put_number(room: &mut [u8], digits: &mut zmij::Buffer, value: f64) -> usize {
    if !value.is_finite() {
        let text: &[u8] = if value.is_nan() {
            b"NaN"
        } else if value > 0.0 {
            b"inf"
        } else {
            b"-inf"
        };
        return put_text(room, text);
    }
    let text = digits.format_finite(value).as_bytes();
    if value.abs() < 1e16 {
        return put_text(room, text);
    }
    match text.iter().position(|&b| b == b'+') {
        None => put_text(room, text),
        Some(plus) => {
            let head = put_text(room, &text[..plus]);
            head + put_text(&mut room[head..], &text[plus + 1..])
        }
    }
}

/// Copy `text` to the start of `room` and return its length.
///
/// Why not `copy_from_slice`: a copy of a length known only at run time is
/// a call to `memcpy`, dear for a number's 4 to 24 bytes. Two moves of a fixed size whose ranges overlap in the middle cover any
/// length from 8 (or 16) to twice that without a call, and write nothing
/// past the text. `copies_of_any_short_text_are_exact` checks every length.
#[inline]
fn put_text(room: &mut [u8], text: &[u8]) -> usize {
    let n = text.len();
    if n >= 16 {
        room[..16].copy_from_slice(&text[..16]);
        room[n - 16..n].copy_from_slice(&text[n - 16..]);
    } else if n >= 8 {
        room[..8].copy_from_slice(&text[..8]);
        room[n - 8..n].copy_from_slice(&text[n - 8..]);
    } else {
        room[..n].copy_from_slice(text);
    }
    n
}

pub use auvtrack_core::columns::{Axes, Column, Origin};

/// Index in [`columns::SAMPLE`] after which [`columns::COMMANDED`] go (`tau_r`).
const COMMANDED_AFTER: usize = 18;

/// The documented columns of a run's CSV in file order (the column table
/// of `auvtrack_core::columns`): [`columns::SAMPLE`], with
/// [`columns::COMMANDED`] after `tau_r` when `commanded`. A run writes
/// those it has (a controller without D̂ or TD channels writes fewer), then
/// any other controller channels and vehicle states (see [`CsvRecorder`]).
pub fn sample_columns(commanded: bool) -> Vec<Column> {
    let (head, tail) = columns::SAMPLE.split_at(COMMANDED_AFTER + 1);
    let extra: &[Column] = if commanded { &columns::COMMANDED } else { &[] };
    head.iter().chain(extra).chain(tail).copied().collect()
}

/// Where a CSV column's value comes from in a [`Frame`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    Time,
    State(usize),
    Reference(usize),
    DesiredPitch,
    DesiredYaw,
    Applied(usize),
    Commanded(usize),
    Lumped(usize),
    Error(usize),
    Kb,
    Channel(usize),
    Full(usize),
    Input(usize),
}

/// The state and inputs of a frame as arrays, made once per row (not once
/// per column: building the array costs about as much as the rest of a
/// column's lookup).
struct Indexed {
    state: [f64; 10],
    applied: [f64; 3],
    commanded: [f64; 3],
}

impl Indexed {
    fn of(f: &Frame) -> Self {
        Self {
            state: f.state.to_array(),
            applied: f.applied.to_array(),
            commanded: f.commanded.to_array(),
        }
    }
}

impl Slot {
    /// The value of the slot in `f` (`ix` made from `f`), with the recorded
    /// (continuous) ψd `psi_d`.
    fn value(self, f: &Frame, ix: &Indexed, psi_d: f64) -> f64 {
        match self {
            Slot::Time => f.t,
            Slot::State(i) => ix.state[i],
            Slot::Reference(i) => f.reference.p[i],
            Slot::DesiredPitch => f.desired.theta_d,
            Slot::DesiredYaw => psi_d,
            Slot::Applied(i) => ix.applied[i],
            Slot::Commanded(i) => ix.commanded[i],
            Slot::Lumped(i) => f.lumped[i],
            Slot::Error(i) => f.errors.e[i],
            Slot::Kb => f.barrier.kb,
            Slot::Channel(i) => f.channels[i],
            Slot::Full(i) => f.full[i],
            Slot::Input(i) => f.inputs[i],
        }
    }

    /// The slot of a documented column the loop computes for every
    /// controller, `None` for a controller channel.
    fn of_loop(column: &Column) -> Option<Slot> {
        LOOP_SLOTS
            .iter()
            .find_map(|(group, slot)| group.iter().position(|c| c == column).map(slot))
    }
}

/// Columns and the slot of the i-th of them.
type SlotGroup = (&'static [Column], fn(usize) -> Slot);

/// The columns the loop computes for every controller, and their slots.
const LOOP_SLOTS: [SlotGroup; 10] = [
    (&[columns::T], |_| Slot::Time),
    (&[columns::KB], |_| Slot::Kb),
    (&[columns::THETA_D], |_| Slot::DesiredPitch),
    (&[columns::PSI_D], |_| Slot::DesiredYaw),
    (&columns::STATE, Slot::State),
    (&columns::REFERENCE, Slot::Reference),
    (&columns::APPLIED, Slot::Applied),
    (&columns::COMMANDED, Slot::Commanded),
    (&columns::ERRORS, Slot::Error),
    (&columns::LUMPED, Slot::Lumped),
];

/// Whether `name` heads a CSV column as written: non-empty, without a
/// comma, a quote, a space or a line break (which would need quoting).
/// [`CsvWriter`] refuses another; the names a user gives the columns (a
/// controller's telemetry keys, a vehicle model's state and input names)
/// are checked with it before a run starts.
pub fn plain_column_name(name: &str) -> bool {
    !name.is_empty() && !name.bytes().any(|b| b"\",\r\n ".contains(&b))
}

/// The rule [`plain_column_name`] checks, as an error message says it.
pub const PLAIN_COLUMN_NAME: &str =
    "a column name must be non-empty, without comma, quote, space or line break";

/// Whether the loop writes the column `name` itself for every controller
/// (time, state, reference, inputs, true errors, kb(t), D): a
/// controller's own channel may not take such a name.
pub fn loop_writes(name: &str) -> bool {
    sample_columns(true)
        .iter()
        .any(|c| c.name == name && Slot::of_loop(c).is_some())
}

/// The columns of a run and where each value comes from: the documented
/// columns ([`sample_columns`]) that the run has, then the controller's
/// other channels, then the vehicle's states beyond the ten-state
/// projection, then the plant's own inputs.
fn run_columns(layout: &Layout<'_>, commanded: bool) -> Vec<(String, Slot)> {
    let mut out: Vec<(String, Slot)> = Vec::new();
    for column in sample_columns(commanded) {
        let slot = Slot::of_loop(&column).or_else(|| {
            layout
                .channels
                .iter()
                .position(|c| c == column.name)
                .map(Slot::Channel)
        });
        if let Some(slot) = slot {
            out.push((column.name.to_string(), slot));
        }
    }
    for (i, c) in layout.channels.iter().enumerate() {
        if !out.iter().any(|(n, _)| n == c) {
            out.push((c.clone(), Slot::Channel(i)));
        }
    }
    for (i, c) in layout.state.iter().enumerate() {
        if !State::FIELDS.contains(&c.as_str()) {
            out.push((c.clone(), Slot::Full(i)));
        }
    }
    for (i, c) in layout.inputs.iter().enumerate() {
        out.push((c.clone(), Slot::Input(i)));
    }
    out
}

/// Whether a run of `scenario` writes the commanded inputs
/// ([`columns::COMMANDED`]): when it models actuators, or when the vehicle
/// has its own (REMUS 100 under a feedback law).
fn writes_commanded(scenario: &crate::Scenario) -> bool {
    let own_actuators =
        scenario.vehicle.kind == crate::scenario::VehicleKind::Remus100 && !scenario.is_open_loop();
    !scenario.actuators.is_ideal() || own_actuators
}

/// `psi_d` recorded continuous.
///
/// The controllers use ψd wrapped to [−π, π) (`docs/model.md` §10); the
/// recorded `psi_d` is ψd + 2πn with n chosen at every sample so that the
/// value is nearest to the previous one, starting from the branch nearest
/// ψ(0), the initial yaw. So `psi − psi_d` is continuous along a run, like
/// `psi` itself. Every sample passes through [`ContinuousYaw::follow`]
/// (decimation happens after), so the branch follows the turns between
/// written rows.
#[derive(Clone, Copy, Debug, Default)]
struct ContinuousYaw {
    /// The previous recorded ψd, or none before the first sample.
    previous: Option<f64>,
}

impl ContinuousYaw {
    /// The recorded ψd of a sample whose yaw is `psi` and desired yaw `raw`.
    fn follow(&mut self, psi: f64, raw: f64) -> f64 {
        let near = self.previous.unwrap_or(psi);
        let turns = ((near - raw) / std::f64::consts::TAU).round();
        let continuous = raw + std::f64::consts::TAU * turns;
        if continuous.is_finite() {
            self.previous = Some(continuous);
            continuous
        } else {
            raw
        }
    }
}

/// Turns frames into rows of a run's columns (see [`sample_columns`]): the
/// one place that says where each column's value comes from, shared by the
/// CSV writer and the in-memory columns.
#[derive(Clone, Debug, Default)]
struct Rows {
    slots: Vec<Slot>,
    yaw: ContinuousYaw,
    /// The recorded ψd of the latest sample.
    psi_d: f64,
    row: Vec<f64>,
}

impl Rows {
    /// The rows of a run with `layout`, and the column names.
    fn start(layout: &Layout<'_>, commanded: bool) -> (Self, Vec<String>) {
        let columns = run_columns(layout, commanded);
        let rows = Self {
            row: vec![0.0; columns.len()],
            slots: columns.iter().map(|(_, s)| *s).collect(),
            yaw: ContinuousYaw::default(),
            psi_d: f64::NAN,
        };
        (rows, columns.into_iter().map(|(n, _)| n).collect())
    }

    /// Follow the ψd branch through `frame` (every sample, before decimation).
    fn follow(&mut self, frame: &Frame) {
        self.psi_d = self.yaw.follow(frame.state.psi, frame.desired.psi_d);
    }

    /// The row of `frame`, the latest frame followed.
    fn row(&mut self, frame: &Frame) -> &[f64] {
        let ix = Indexed::of(frame);
        for (value, slot) in self.row.iter_mut().zip(&self.slots) {
            *value = slot.value(frame, &ix, self.psi_d);
        }
        &self.row
    }
}

/// Writes a run's columns (the documented [`sample_columns`] the run has,
/// then other controller channels and vehicle states) at full precision
/// (see [`CsvWriter`]), one row every `decimation` samples and the last one.
pub struct CsvRecorder {
    /// The file until the run starts and the header is known.
    file: Option<File>,
    writer: Option<CsvWriter<File>>,
    rows: Rows,
    decimation: u32,
    commanded: bool,
}

impl CsvRecorder {
    /// Create the file; the header is written when the run starts.
    pub fn create(path: &Path, decimation: u32) -> io::Result<Self> {
        Self::create_with(path, decimation, false)
    }

    /// The recorder for a run of `scenario`: its decimation, plus the
    /// commanded-input columns when it models actuators or the vehicle has
    /// its own.
    pub fn for_scenario(path: &Path, scenario: &crate::Scenario) -> io::Result<Self> {
        Self::create_with(
            path,
            scenario.simulation.decimation,
            writes_commanded(scenario),
        )
    }

    fn create_with(path: &Path, decimation: u32, commanded: bool) -> io::Result<Self> {
        Ok(Self {
            file: Some(File::create(path)?),
            writer: None,
            rows: Rows::default(),
            decimation,
            commanded,
        })
    }

    /// Flush buffered rows to disk.
    pub fn flush(&mut self) -> io::Result<()> {
        self.writer.as_mut().map_or(Ok(()), CsvWriter::flush)
    }

    fn write_row(&mut self, frame: &Frame) -> io::Result<()> {
        let row = self.rows.row(frame);
        match self.writer.as_mut() {
            Some(w) => w.write_row(row),
            None => Err(io::Error::other("a CSV row before the run started")),
        }
    }
}

impl Recorder for CsvRecorder {
    fn start(&mut self, layout: &Layout<'_>) -> io::Result<()> {
        let (rows, names) = Rows::start(layout, self.commanded);
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let file = self
            .file
            .take()
            .ok_or_else(|| io::Error::other("a CSV recorder serves one run"))?;
        self.writer = Some(CsvWriter::new(file, &names)?);
        self.rows = rows;
        Ok(())
    }

    fn record(&mut self, frame: &Frame) -> io::Result<()> {
        self.rows.follow(frame);
        if keep(frame.k, self.decimation) {
            self.write_row(frame)?;
        }
        Ok(())
    }

    fn finish(&mut self, last: Option<&Frame>) -> io::Result<()> {
        if let Some(f) = last.filter(|f| !keep(f.k, self.decimation)) {
            self.write_row(f)?;
        }
        self.flush()
    }
}

/// A run's recorded columns in memory, column by column: the same names
/// and values as its CSV (for the figures, and for callers that want the
/// series without a file).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Columns {
    /// Column names, in CSV order.
    pub names: Vec<String>,
    /// One series per name, one value per kept sample.
    pub values: Vec<Vec<f64>>,
}

impl Columns {
    /// The series called `name`, if the run has it.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(&self.values[i])
    }

    /// Rows held.
    pub fn rows(&self) -> usize {
        self.values.first().map_or(0, Vec::len)
    }

    /// Of the CSV rows of a run of `scenario` (these columns), the rows
    /// [`ColumnRecorder::for_figures`] keeps: every
    /// `figure_coarsening`-th and the last (the sample the run ended on).
    pub fn figure_rows(&self, scenario: &crate::Scenario) -> Self {
        let every = usize::try_from(figure_coarsening(scenario)).unwrap_or(usize::MAX);
        let last = self.rows().saturating_sub(1);
        let kept = |i: &usize| i % every == 0 || *i == last;
        Self {
            names: self.names.clone(),
            values: self
                .values
                .iter()
                .map(|col| (0..col.len()).filter(kept).map(|i| col[i]).collect())
                .collect(),
        }
    }

    /// Write the columns into `out` as [`CsvRecorder`] writes a run's CSV
    /// (the same header and numbers: the file of the same rows).
    pub fn write_csv<W: Write>(&self, out: W) -> io::Result<()> {
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        let mut w = CsvWriter::new(out, &names)?;
        let mut row = vec![0.0; names.len()];
        for i in 0..self.rows() {
            for (value, col) in row.iter_mut().zip(&self.values) {
                *value = col[i];
            }
            w.write_row(&row)?;
        }
        w.flush()
    }
}

/// Keeps a run's CSV columns in memory ([`Columns`]), one row every
/// `decimation` samples and the last one.
#[derive(Clone, Debug, Default)]
pub struct ColumnRecorder {
    rows: Rows,
    decimation: u32,
    commanded: bool,
    expected: usize,
    /// The columns kept so far.
    pub columns: Columns,
}

/// Most rows the figures of a run are drawn from ([`ColumnRecorder::for_figures`]).
pub const MAX_FIGURE_ROWS: usize = 20_000;

/// How many of a run's CSV rows make one row of its figures: 1 unless the
/// CSV has more than [`MAX_FIGURE_ROWS`] rows.
fn figure_coarsening(scenario: &crate::Scenario) -> u64 {
    let sim = &scenario.simulation;
    let rows = sim.last_sample() / u64::from(sim.decimation.max(1)) + 1;
    rows.div_ceil(MAX_FIGURE_ROWS as u64).max(1)
}

impl ColumnRecorder {
    /// Keep one row every `decimation` samples, with room for `expected`
    /// rows, with the commanded-input columns when `commanded`.
    pub fn new(decimation: u32, expected: usize, commanded: bool) -> Self {
        Self {
            decimation,
            expected,
            commanded,
            ..Self::default()
        }
    }

    /// The recorder for a run of `scenario` (its decimation; the commanded
    /// inputs when it models actuators).
    pub fn for_scenario(scenario: &crate::Scenario) -> Self {
        let sim = &scenario.simulation;
        // Room up front, but bounded: a long run's columns grow as it goes.
        let expected =
            (sim.last_sample() / u64::from(sim.decimation.max(1)) + 2).min(1 << 16) as usize;
        Self::new(sim.decimation, expected, writes_commanded(scenario))
    }

    /// The recorder of the rows the figures are drawn from: the scenario's
    /// decimation, coarsened so that at most [`MAX_FIGURE_ROWS`] rows are
    /// kept (memory independent of the run's length; every scenario whose
    /// CSV has fewer rows draws from exactly its CSV rows).
    pub fn for_figures(scenario: &crate::Scenario) -> Self {
        let sim = &scenario.simulation;
        let decimation =
            u64::from(sim.decimation.max(1)).saturating_mul(figure_coarsening(scenario));
        let decimation = u32::try_from(decimation).unwrap_or(u32::MAX);
        let expected = (sim.last_sample() / u64::from(decimation) + 2) as usize;
        Self::new(
            decimation,
            expected.min(MAX_FIGURE_ROWS + 2),
            writes_commanded(scenario),
        )
    }

    fn keep_row(&mut self, frame: &Frame) {
        let row = self.rows.row(frame);
        for (series, value) in self.columns.values.iter_mut().zip(row) {
            series.push(*value);
        }
    }
}

impl Recorder for ColumnRecorder {
    fn start(&mut self, layout: &Layout<'_>) -> io::Result<()> {
        let (rows, names) = Rows::start(layout, self.commanded);
        self.rows = rows;
        self.columns = Columns {
            values: vec![Vec::with_capacity(self.expected); names.len()],
            names,
        };
        Ok(())
    }

    fn record(&mut self, frame: &Frame) -> io::Result<()> {
        self.rows.follow(frame);
        if keep(frame.k, self.decimation) {
            self.keep_row(frame);
        }
        Ok(())
    }

    fn finish(&mut self, last: Option<&Frame>) -> io::Result<()> {
        if let Some(f) = last.filter(|f| !keep(f.k, self.decimation)) {
            self.keep_row(f);
        }
        Ok(())
    }
}

/// Keeps decimated samples of a backstepping run in memory for the figures,
/// as typed [`Sample`]s (read from the controller's channels named in
/// [`Telemetry::CHANNELS`]; a channel the controller lacks reads NaN).
#[derive(Clone, Debug, Default)]
pub struct TraceRecorder {
    decimation: u32,
    /// Index of each of [`Telemetry::CHANNELS`] among the run's channels.
    channels: Vec<Option<usize>>,
    /// The kept samples.
    pub samples: Vec<Sample>,
}

impl TraceRecorder {
    /// Keep one sample every `decimation`, with room for `expected` samples.
    pub fn new(decimation: u32, expected: usize) -> Self {
        Self {
            decimation,
            channels: Vec::new(),
            samples: Vec::with_capacity(expected),
        }
    }

    fn sample(&self, f: &Frame) -> Sample {
        let values: [f64; 20] = core::array::from_fn(|i| {
            self.channels
                .get(i)
                .copied()
                .flatten()
                .map_or(f64::NAN, |j| f.channels[j])
        });
        Sample {
            k: f.k,
            t: f.t,
            state: f.state,
            reference: f.reference,
            applied: f.applied,
            lumped: f.lumped,
            telemetry: Telemetry::from_channels(
                &values,
                &f.state,
                f.commanded,
                f.desired,
                f.errors,
                f.barrier,
            ),
        }
    }
}

impl Recorder for TraceRecorder {
    fn start(&mut self, layout: &Layout<'_>) -> io::Result<()> {
        self.channels = Telemetry::CHANNELS
            .iter()
            .map(|name| layout.channels.iter().position(|c| c == name))
            .collect();
        Ok(())
    }

    fn record(&mut self, frame: &Frame) -> io::Result<()> {
        if keep(frame.k, self.decimation) {
            let sample = self.sample(frame);
            self.samples.push(sample);
        }
        Ok(())
    }

    fn finish(&mut self, last: Option<&Frame>) -> io::Result<()> {
        if let Some(f) = last.filter(|f| !keep(f.k, self.decimation)) {
            let sample = self.sample(f);
            self.samples.push(sample);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_draw_from_a_bounded_number_of_rows() {
        let mut s = crate::Scenario::default();
        // The paper run: exactly the CSV's rows.
        assert_eq!(
            ColumnRecorder::for_figures(&s).decimation,
            s.simulation.decimation
        );
        s.simulation.duration = 1e5;
        let r = ColumnRecorder::for_figures(&s);
        let rows = s.simulation.last_sample() / u64::from(r.decimation) + 2;
        assert!(rows <= MAX_FIGURE_ROWS as u64 + 2, "{rows} rows");
        assert!(r.expected <= MAX_FIGURE_ROWS + 2);
        assert_eq!(
            r.decimation % s.simulation.decimation,
            0,
            "a multiple of the CSV's"
        );
    }

    #[test]
    fn decimation_keeps_every_nth_and_the_last() {
        let mut trace = TraceRecorder::new(10, 4);
        let mut frame = Frame::default();
        for k in 0..=23 {
            frame.k = k;
            trace.record(&frame).unwrap();
        }
        trace.finish(Some(&frame)).unwrap();
        let kept: Vec<u64> = trace.samples.iter().map(|s| s.k).collect();
        assert_eq!(kept, vec![0, 10, 20, 23]);
    }
}

#[cfg(test)]
mod column_tests {
    use super::*;

    /// The text the general `csv` writer with ryu fields gives for `rows`.
    fn csv_crate_text(names: &[&str], rows: &[Vec<f64>]) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(names).unwrap();
        let mut b = ryu::Buffer::new();
        for row in rows {
            for v in row {
                w.write_field(b.format(*v)).unwrap();
            }
            w.write_record(None::<&[u8]>).unwrap();
        }
        w.into_inner().unwrap()
    }

    fn writer_text(names: &[&str], rows: &[Vec<f64>]) -> Vec<u8> {
        let mut buf = Vec::new();
        {
            let mut w = CsvWriter::new(&mut buf, names).unwrap();
            for row in rows {
                w.write_row(row).unwrap();
            }
            w.flush().unwrap();
        }
        buf
    }

    #[test]
    fn writer_text_is_the_csv_crate_text() {
        let names = ["t", "x", "tau_u_cmd"];
        let rows = vec![
            vec![0.0, -0.0, 150.0],
            vec![2.4e-5, -0.19739555984988078, 1e300],
            vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
            vec![f64::MIN_POSITIVE, 5e-324, -1.0 / 3.0],
            vec![1e15, 9.999999999999998e15, 1e16],
            vec![-1.5e16, 123456789012345680.0, f64::MAX],
            vec![1e-5, 1e-6, 0.0001],
            vec![1e-7, 12345.678, -7e22],
        ];
        assert_eq!(
            String::from_utf8(writer_text(&names, &rows)).unwrap(),
            String::from_utf8(csv_crate_text(&names, &rows)).unwrap()
        );
    }

    #[test]
    fn copies_of_any_short_text_are_exact() {
        let text: Vec<u8> = (b'a'..=b'z').collect();
        for n in 0..=MAX_FIELD {
            let mut room = [b'#'; MAX_FIELD + 8];
            assert_eq!(put_text(&mut room, &text[..n]), n);
            assert_eq!(room[..n], text[..n], "length {n}");
            assert!(room[n..].iter().all(|&b| b == b'#'), "length {n}");
        }
    }

    #[test]
    fn rows_across_many_blocks_and_a_long_header_are_written_whole() {
        // 3,000 rows of 40 numbers (about 20 blocks) under a header longer
        // than a block.
        let long: Vec<String> = (0..40)
            .map(|i| format!("c{i}_{}", "x".repeat(2000)))
            .collect();
        let names: Vec<&str> = long.iter().map(String::as_str).collect();
        let mut bits = 0x9e37_79b9_7f4a_7c15_u64;
        let rows: Vec<Vec<f64>> = (0..3000)
            .map(|_| {
                (0..40)
                    .map(|_| {
                        bits ^= bits << 13;
                        bits ^= bits >> 7;
                        bits ^= bits << 17;
                        f64::from_bits(bits)
                    })
                    .collect()
            })
            .collect();
        assert_eq!(writer_text(&names, &rows), csv_crate_text(&names, &rows));
    }

    #[test]
    fn names_that_need_quoting_and_short_rows_are_refused() {
        for bad in ["a,b", "a\"", "a b", "", "x\n"] {
            assert!(CsvWriter::new(Vec::new(), &["t", bad]).is_err(), "{bad:?}");
        }
        let mut w = CsvWriter::new(Vec::new(), &["t", "x"]).unwrap();
        assert!(w.write_row(&[1.0]).is_err());
        assert!(w.write_row(&[1.0, 2.0, 3.0]).is_err());
    }

    /// Any bit pattern, and often the kinds a writer might treat apart:
    /// subnormals, ±0, whole numbers, ±inf and NaN.
    fn numbers() -> impl proptest::strategy::Strategy<Value = f64> {
        use proptest::prelude::*;
        prop_oneof![
            4 => any::<u64>().prop_map(f64::from_bits),
            1 => (any::<bool>(), 0..1u64 << 52)
                .prop_map(|(neg, m)| f64::from_bits(u64::from(neg) << 63 | m)),
            1 => any::<i32>().prop_map(f64::from),
            1 => prop::sample::select(vec![0.0, -0.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN]),
        ]
    }

    proptest::proptest! {
        #[test]
        fn any_numbers_are_written_as_the_csv_crate_writes_them(
            row in proptest::collection::vec(numbers(), 1..40)
        ) {
            let names: Vec<String> = (0..row.len()).map(|i| format!("c{i}")).collect();
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            let rows = vec![row.clone(), row];
            proptest::prop_assert_eq!(writer_text(&names, &rows), csv_crate_text(&names, &rows));
        }
    }

    #[test]
    fn csv_columns_hold_the_values_of_the_typed_sample() {
        let names: Vec<&str> = columns::SAMPLE.iter().map(|c| c.name).collect();
        assert_eq!(names, Sample::COLUMNS);
        let with: Vec<&str> = sample_columns(true).iter().map(|c| c.name).collect();
        assert_eq!(
            with[16..22],
            [
                "tau_u",
                "tau_q",
                "tau_r",
                "tau_u_cmd",
                "tau_q_cmd",
                "tau_r_cmd"
            ]
        );
        assert_eq!(with.len(), 49);
        // A short paper run of the ADRC: every written row equals the
        // typed sample of the same step, bit for bit (psi_d modulo 2π).
        let mut scenario = crate::Scenario::default();
        scenario.simulation.duration = 1.0;
        scenario.simulation.decimation = 1;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("adrc.csv");
        let mut csv = CsvRecorder::for_scenario(&path, &scenario).unwrap();
        let mut trace = TraceRecorder::new(1, 101);
        let never = std::sync::atomic::AtomicBool::new(false);
        crate::run(
            &scenario,
            crate::ControllerKind::Adrc,
            &mut [&mut csv, &mut trace],
            &never,
        )
        .unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap().split(',').collect::<Vec<_>>(), names);
        let psi_d = names.iter().position(|n| *n == "psi_d").unwrap();
        let mut rows = 0;
        for (line, sample) in lines.zip(&trace.samples) {
            let expected = sample.row();
            for (i, field) in line.split(',').enumerate() {
                let got: f64 = field.parse().unwrap();
                if i == psi_d {
                    let turns = (got - expected[i]) / std::f64::consts::TAU;
                    assert!((turns - turns.round()).abs() < 1e-12, "psi_d {got}");
                } else {
                    assert_eq!(got.to_bits(), expected[i].to_bits(), "{}", names[i]);
                }
            }
            rows += 1;
        }
        assert_eq!(rows, 101);
    }

    #[test]
    fn psi_d_is_recorded_continuous_from_the_branch_nearest_the_initial_yaw() {
        use std::f64::consts::{PI, TAU};
        let mut yaw = ContinuousYaw::default();
        // ψ(0) = 2π + 0.1: the first ψd = 0.2 is recorded on the branch 2π + 0.2.
        let first = yaw.follow(TAU + 0.1, 0.2);
        assert!((first - (TAU + 0.2)).abs() < 1e-15, "{first}");
        // ψd turning steadily by 0.5 rad a sample, wrapped: recorded without jumps.
        let mut expected = TAU + 0.2;
        for k in 1..40 {
            expected += 0.5;
            let wrapped = auvtrack_core::math::wrap(expected);
            assert!(wrapped < PI);
            let got = yaw.follow(0.0, wrapped);
            assert!(
                (got - expected).abs() < 1e-12,
                "k = {k}: {got} vs {expected}"
            );
        }
        // The recorded value always equals the law's ψd modulo 2π.
        let got = yaw.follow(0.0, -3.0);
        assert!(((got + 3.0) / TAU - ((got + 3.0) / TAU).round()).abs() < 1e-12);
        // A non-finite ψd is recorded as it is and does not lose the branch.
        assert!(yaw.follow(0.0, f64::NAN).is_nan());
        let after = yaw.follow(0.0, -3.0);
        assert_eq!(after, got);
    }
}

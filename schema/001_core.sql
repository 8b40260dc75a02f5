-- 001_core.sql - the ingestion tables: who pitched, what was recorded, what went wrong.
--
-- Applied once by db.c when PRAGMA user_version < 1.  Every table has an integer primary key
-- `id`; a reference to another table is named `<table>_id`.  Lengths are metres, masses kg,
-- speeds m/s, times s, angles rad inside the database (MODEL.md section 1).  Deleting a trial
-- deletes everything recorded for it (ON DELETE CASCADE), which is how --replace works.

-- pitcher: one row per pitcher.  `code` is the lab's identifier (the `pitcher` column of
-- subjects.csv and trials.csv).  `throws` is the real throwing hand; kinematics mirrors
-- left-handers so that computation always sees a right arm.  Either birth_date (ISO 8601)
-- or age (years at the first session) may be known.  `level`: high school, college, pro...
CREATE TABLE pitcher (
    id          INTEGER PRIMARY KEY,
    code        TEXT NOT NULL UNIQUE,
    throws      TEXT CHECK (throws IN ('R', 'L')),
    birth_date  TEXT,
    age         REAL,
    level       TEXT
);

-- anthropometrics: measured body dimensions of a pitcher, in SI units, one row per
-- measurement occasion and source (a subjects.csv path, or a file-name pattern such as
-- Driveline's height/weight fields).  Measured values win over marker estimates
-- (MODEL.md section 4).  Other measured lengths are in anthropometric_length.
CREATE TABLE anthropometrics (
    id             INTEGER PRIMARY KEY,
    pitcher_id     INTEGER NOT NULL REFERENCES pitcher(id) ON DELETE CASCADE,
    measured_on    TEXT,
    height_m       REAL CHECK (height_m IS NULL OR height_m > 0),
    mass_kg        REAL CHECK (mass_kg IS NULL OR mass_kg > 0),
    elbow_width_m  REAL CHECK (elbow_width_m IS NULL OR elbow_width_m > 0),
    wrist_width_m  REAL CHECK (wrist_width_m IS NULL OR wrist_width_m > 0),
    source         TEXT NOT NULL,
    UNIQUE (pitcher_id, measured_on, source)
);
CREATE INDEX anthropometrics_pitcher ON anthropometrics(pitcher_id);

-- anthropometric_length: any further measured length of a subjects.csv row (a column
-- `<name>_<unit>` such as `forearm_length_cm`), converted to metres; `name` drops the unit.
CREATE TABLE anthropometric_length (
    id                  INTEGER PRIMARY KEY,
    anthropometrics_id  INTEGER NOT NULL REFERENCES anthropometrics(id) ON DELETE CASCADE,
    name                TEXT NOT NULL,
    value_m             REAL NOT NULL,
    UNIQUE (anthropometrics_id, name)
);

-- marker_map: a named map from a lab's marker labels to the model's names (MODEL.md
-- section 2), imported by `pitchlab import markers`.  A session without a map uses the
-- built-in default (importers/names.c: the dissertation's Appendix B names and common lab
-- spellings).
CREATE TABLE marker_map (
    id      INTEGER PRIMARY KEY,
    name    TEXT NOT NULL UNIQUE,
    source  TEXT NOT NULL
);

-- marker_map_entry: one label of a map.  Labels compare case-insensitively and without
-- their `Subject:` prefix.
CREATE TABLE marker_map_entry (
    id             INTEGER PRIMARY KEY,
    marker_map_id  INTEGER NOT NULL REFERENCES marker_map(id) ON DELETE CASCADE,
    label          TEXT NOT NULL COLLATE NOCASE,
    model_name     TEXT NOT NULL,
    UNIQUE (marker_map_id, label)
);

-- session: one visit of a pitcher to a lab (pitcher + date).  `throw_direction` is the lab
-- axis the pitcher throws along ('+X', '-X', '+Y', '-Y'; MODEL.md section 1).
CREATE TABLE session (
    id               INTEGER PRIMARY KEY,
    pitcher_id       INTEGER NOT NULL REFERENCES pitcher(id) ON DELETE CASCADE,
    date             TEXT NOT NULL,
    lab              TEXT,
    marker_map_id    INTEGER REFERENCES marker_map(id),
    throw_direction  TEXT NOT NULL DEFAULT '+X'
                     CHECK (throw_direction IN ('+X', '-X', '+Y', '-Y')),
    UNIQUE (pitcher_id, date)
);

-- trial: one imported C3D file.  `path` is the absolute path at import; `content_hash`
-- (128-bit, hex) detects a changed file under the same path.  Rates in Hz; `frames` is the
-- number of point frames, `first_frame` the file's first frame number (C3D frames count
-- from 1).  `kind`: pitch, model, static or rom (range of motion).  The pitch columns come
-- from trials.csv or a file-name pattern; they stay NULL until one is imported.
-- n_markers / n_analog are the counts written with the trial, so a reader can check that a
-- trial is whole.  `warnings` holds the reader's notes on self-contradicting files.
CREATE TABLE trial (
    id              INTEGER PRIMARY KEY,
    session_id      INTEGER REFERENCES session(id) ON DELETE SET NULL,
    path            TEXT NOT NULL UNIQUE,
    content_hash    TEXT NOT NULL,
    bytes           INTEGER NOT NULL,
    point_rate      REAL,
    analog_rate     REAL,
    frames          INTEGER NOT NULL,
    first_frame     INTEGER NOT NULL DEFAULT 1,
    point_units     TEXT,
    kind            TEXT NOT NULL DEFAULT 'pitch' CHECK (kind IN ('pitch', 'model', 'static', 'rom')),
    pitch_type      TEXT,
    ball_speed_mps  REAL CHECK (ball_speed_mps IS NULL OR ball_speed_mps > 0),
    pitch_number    INTEGER,
    n_markers       INTEGER NOT NULL,
    n_analog        INTEGER NOT NULL,
    imported_at     TEXT NOT NULL,
    pitchlab_version TEXT NOT NULL,
    warnings        TEXT
);
CREATE INDEX trial_session ON trial(session_id);

-- marker: one 3-D point of a trial.  `label` is as in the file (with any `Subject:` prefix),
-- `subject` and `bare_label` its two halves, `model_name` the marker-map name (NULL when the
-- map does not know the label).  `point_kind`: marker, angle, force, moment, power, scalar
-- (C3D POINT:ANGLES etc.); only markers are converted to metres.  `samples` is a BLOB of
-- frames x 4 little-endian float32: x, y, z (metres for markers) and the residual (negative
-- = missing sample, coordinates then 0); `camera_mask` a BLOB of one byte per frame.
CREATE TABLE marker (
    id           INTEGER PRIMARY KEY,
    trial_id     INTEGER NOT NULL REFERENCES trial(id) ON DELETE CASCADE,
    idx          INTEGER NOT NULL,
    label        TEXT NOT NULL,
    subject      TEXT,
    bare_label   TEXT NOT NULL,
    model_name   TEXT,
    description  TEXT,
    point_kind   TEXT NOT NULL DEFAULT 'marker',
    n_valid      INTEGER NOT NULL,
    samples      BLOB NOT NULL,
    camera_mask  BLOB,
    UNIQUE (trial_id, idx)
);

-- analog_channel: one analog channel of a trial, already scaled to its units:
-- value = (raw - offset) x scale x gen_scale (C3D ANALOG group).  `samples` is a BLOB of
-- little-endian float32 at `rate` Hz (frames x samples per frame values).
CREATE TABLE analog_channel (
    id           INTEGER PRIMARY KEY,
    trial_id     INTEGER NOT NULL REFERENCES trial(id) ON DELETE CASCADE,
    idx          INTEGER NOT NULL,
    label        TEXT NOT NULL,
    description  TEXT,
    units        TEXT,
    rate         REAL NOT NULL,
    scale        REAL NOT NULL,
    offset       REAL NOT NULL,
    gen_scale    REAL NOT NULL,
    n_samples    INTEGER NOT NULL,
    samples      BLOB NOT NULL,
    UNIQUE (trial_id, idx)
);

-- event: an event stored in the file: `source` is 'header' (the header event block) or
-- 'EVENT' (the EVENT group).  `frame` is 0-based within the trial (time x point rate,
-- rounded, minus the first frame), NULL when the time falls outside the trial.
CREATE TABLE event (
    id        INTEGER PRIMARY KEY,
    trial_id  INTEGER NOT NULL REFERENCES trial(id) ON DELETE CASCADE,
    label     TEXT NOT NULL,
    context   TEXT,
    time_s    REAL NOT NULL,
    frame     INTEGER,
    source    TEXT NOT NULL CHECK (source IN ('header', 'EVENT'))
);
CREATE INDEX event_trial ON event(trial_id);

-- force_platform: one plate of the FORCE_PLATFORM group.  `corners` (4 x 3, metres, lab),
-- `origin` (3, file units as stored), `channels` (1-based analog channel numbers) and
-- `cal_matrix` (row-major) are JSON arrays, so later stages compute ground reaction force
-- and centre of pressure without the file.
CREATE TABLE force_platform (
    id          INTEGER PRIMARY KEY,
    trial_id    INTEGER NOT NULL REFERENCES trial(id) ON DELETE CASCADE,
    idx         INTEGER NOT NULL,
    type        INTEGER NOT NULL,
    corners     TEXT NOT NULL,
    origin      TEXT NOT NULL,
    channels    TEXT NOT NULL,
    cal_matrix  TEXT,
    UNIQUE (trial_id, idx)
);

-- c3d_parameter: every parameter of the file's parameter section, so nothing the file said
-- is lost: `type` is the C3D type (-1 char, 1 byte, 2 int16, 4 float), `dims` a JSON array,
-- `value` a JSON array of the values (strings for char parameters, split along the first
-- dimension).
CREATE TABLE c3d_parameter (
    id           INTEGER PRIMARY KEY,
    trial_id     INTEGER NOT NULL REFERENCES trial(id) ON DELETE CASCADE,
    group_name   TEXT NOT NULL,
    name         TEXT NOT NULL,
    type         INTEGER NOT NULL,
    dims         TEXT NOT NULL,
    value        TEXT NOT NULL,
    description  TEXT,
    locked       INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX c3d_parameter_trial ON c3d_parameter(trial_id);

-- trial_manifest: the rows of trials.csv (or fields of a file-name pattern), keyed by the
-- absolute path of the file they describe.  Imported before or after the C3D file; whichever
-- comes second links the trial to its session and fills its pitch columns.
CREATE TABLE trial_manifest (
    id              INTEGER PRIMARY KEY,
    path            TEXT NOT NULL UNIQUE,
    pitcher_code    TEXT,
    session_date    TEXT,
    pitch_type      TEXT,
    pitch_number    INTEGER,
    ball_speed_mps  REAL,
    kind            TEXT CHECK (kind IS NULL OR kind IN ('pitch', 'model', 'static', 'rom')),
    source          TEXT NOT NULL,
    line            INTEGER
);

-- extra_value: CSV columns that pitchlab does not know, kept rather than dropped:
-- (`entity` = 'pitcher' or 'trial_manifest', `entity_id`, column `name`, `value` as text).
CREATE TABLE extra_value (
    id         INTEGER PRIMARY KEY,
    entity     TEXT NOT NULL CHECK (entity IN ('pitcher', 'trial_manifest')),
    entity_id  INTEGER NOT NULL,
    name       TEXT NOT NULL,
    value      TEXT,
    UNIQUE (entity, entity_id, name)
);

-- import_error: every file or row that an import rejected.  `offset` is the byte offset in
-- a binary file, `line` (and `field`) the 1-based position in a CSV; `message` the one line
-- that was printed.
CREATE TABLE import_error (
    id        INTEGER PRIMARY KEY,
    file      TEXT NOT NULL,
    offset    INTEGER,
    line      INTEGER,
    field     INTEGER,
    message   TEXT NOT NULL,
    time      TEXT NOT NULL
);

-- model_param: every constant of the model (MODEL.md), with its unit and source.  Numeric
-- parameters use `value`; choices (a table name, a method) use `text_value`.  `pitchlab
-- param set` changes a value and records `changed_at`; results record a hash of this table
-- (see param_set_hash in db.c) so a changed parameter shows which results are stale.
CREATE TABLE model_param (
    id           INTEGER PRIMARY KEY,
    name         TEXT NOT NULL UNIQUE,
    value        REAL,
    text_value   TEXT,
    unit         TEXT NOT NULL,
    source       TEXT NOT NULL,
    description  TEXT NOT NULL,
    changed_at   TEXT,
    CHECK ((value IS NULL) <> (text_value IS NULL))
);

-- meta: key/value facts about the database itself (the hash of the views last installed).
CREATE TABLE meta (
    key    TEXT PRIMARY KEY,
    value  TEXT
);

#include "db/migrations.h"

namespace crosscut::db {
namespace {

// Schema 1: the queue (sweeps, jobs), what a done job reports (results, tallies,
// observables) and the dashboards' views of Eq. 1, the bias and the progress.
constexpr char kSchema1[] = R"sql(
CREATE TABLE sweeps (
  id          INTEGER PRIMARY KEY,
  name        TEXT NOT NULL,
  scenario    TEXT NOT NULL,
  scale       TEXT NOT NULL,
  spec_yaml   TEXT NOT NULL,          -- the spec as submitted
  spec_hash   TEXT NOT NULL,          -- FNV-1a 64 of spec_yaml, hex
  created_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  cancelled   INTEGER NOT NULL DEFAULT 0
);

CREATE TABLE jobs (
  id             INTEGER PRIMARY KEY,
  sweep_id       INTEGER NOT NULL REFERENCES sweeps(id),
  ordinal        INTEGER NOT NULL,     -- position in the sweep's design
  scenario       TEXT NOT NULL,        -- cutter, lifting_cylinder, ...
  parameter      TEXT NOT NULL,        -- the factor varied (one-factor designs) or 'design'
  level          TEXT NOT NULL,        -- its level, or 'name=value ...' for a design point
  level_value    REAL,                 -- numeric level of a one-factor design, for sorting
  replicate      INTEGER NOT NULL,     -- 1-based
  seed           INTEGER NOT NULL,
  job_key        TEXT NOT NULL,        -- hash of scenario, parameters, scale, model, seed
  spec           BLOB NOT NULL,        -- crosscut.v1.JobSpec, serialized
  state          TEXT NOT NULL DEFAULT 'queued'
                 CHECK (state IN ('queued', 'leased', 'done', 'failed', 'cancelled')),
  attempts       INTEGER NOT NULL DEFAULT 0,
  lease_token    TEXT,
  lease_deadline REAL,                 -- unix seconds
  worker         TEXT,
  progress       REAL NOT NULL DEFAULT 0,
  failure        TEXT,
  updated_at     REAL NOT NULL,
  UNIQUE (sweep_id, ordinal)
);
CREATE INDEX jobs_by_state ON jobs(state, id);
CREATE INDEX jobs_by_sweep ON jobs(sweep_id, state);
CREATE INDEX jobs_by_key ON jobs(job_key, state);

-- One row per done job: written once, by the report of the attempt that held the lease.
CREATE TABLE results (
  job_id            INTEGER PRIMARY KEY REFERENCES jobs(id),
  attempt           INTEGER NOT NULL,
  worker            TEXT,
  kernel_version    TEXT NOT NULL,
  spec_hash         TEXT NOT NULL,     -- the sweep's
  job_key           TEXT NOT NULL,
  seed              INTEGER NOT NULL,
  particles         INTEGER NOT NULL,
  steps             INTEGER NOT NULL,
  time_step_s       REAL NOT NULL,
  simulated_time_s  REAL NOT NULL,
  wall_seconds      REAL NOT NULL,
  obstructed        INTEGER NOT NULL,
  overflowed        INTEGER NOT NULL,
  held_mass_kg      REAL NOT NULL,
  mass_balance_ok   INTEGER NOT NULL,
  flowed            INTEGER NOT NULL,
  static_reached    INTEGER NOT NULL,
  reported_at       TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE tallies (
  job_id          INTEGER NOT NULL REFERENCES results(job_id),
  group_index     INTEGER NOT NULL,
  diameter_mm     REAL NOT NULL,         -- the ore's size group
  simulated_diameter_mm REAL NOT NULL,   -- what the scale preset simulated for it
  grade_g_t       REAL NOT NULL,
  lot_mass_kg     REAL NOT NULL,
  lot_count       INTEGER NOT NULL,
  sample_mass_kg  REAL NOT NULL,
  sample_count    INTEGER NOT NULL,
  PRIMARY KEY (job_id, group_index)
);

CREATE TABLE observables (
  job_id  INTEGER NOT NULL REFERENCES results(job_id),
  name    TEXT NOT NULL,
  value   REAL,                        -- NULL where the measurement gave no value
  PRIMARY KEY (job_id, name)
);

-- Paper Eq. 1 per job and size group: the group's share of the sample over its share
-- of the lot, in %.
CREATE VIEW v_job_extraction AS
SELECT j.sweep_id, j.scenario, j.parameter, j.level, j.level_value, j.ordinal, j.replicate, j.id AS job_id,
       t.group_index, t.diameter_mm,
       t.lot_mass_kg, t.sample_mass_kg, t.lot_count, t.sample_count,
       100.0 * (t.sample_mass_kg / s.sample_total) / (t.lot_mass_kg / s.lot_total)
         AS extraction_pct
FROM tallies t
JOIN jobs j ON j.id = t.job_id
JOIN (SELECT job_id, SUM(lot_mass_kg) AS lot_total, SUM(sample_mass_kg) AS sample_total
      FROM tallies GROUP BY job_id) s ON s.job_id = t.job_id
WHERE j.state = 'done' AND t.lot_mass_kg > 0 AND s.sample_total > 0;

-- Mean, sample standard deviation and count of Eq. 1 over the replicates of a level.
CREATE VIEW v_extraction AS
SELECT sweep_id, parameter, level, diameter_mm,
       AVG(extraction_pct) AS mean_pct,
       CASE WHEN COUNT(*) > 1 THEN
         sqrt(MAX(0.0, (SUM(extraction_pct * extraction_pct)
                        - COUNT(*) * AVG(extraction_pct) * AVG(extraction_pct)) / (COUNT(*) - 1)))
       END AS sd_pct,
       COUNT(*) AS n,
       MIN(ordinal) AS first_ordinal, level_value, group_index
FROM v_job_extraction
GROUP BY sweep_id, parameter, level, group_index;

-- Gold grade of lot and sample per job (mass-weighted over the groups) and the bias of
-- paper Table 8, (sample - lot) / lot in %.
CREATE VIEW v_job_bias AS
SELECT j.sweep_id, j.parameter, j.level, j.level_value, j.ordinal, j.replicate, j.id AS job_id,
       SUM(t.lot_mass_kg * t.grade_g_t) / SUM(t.lot_mass_kg) AS lot_grade_g_t,
       SUM(t.sample_mass_kg * t.grade_g_t) / SUM(t.sample_mass_kg) AS sample_grade_g_t,
       100.0 * (SUM(t.sample_mass_kg * t.grade_g_t) / SUM(t.sample_mass_kg))
             / (SUM(t.lot_mass_kg * t.grade_g_t) / SUM(t.lot_mass_kg)) - 100.0 AS bias_pct
FROM tallies t JOIN jobs j ON j.id = t.job_id
WHERE j.state = 'done'
GROUP BY t.job_id
HAVING SUM(t.lot_mass_kg) > 0 AND SUM(t.sample_mass_kg) > 0;

CREATE VIEW v_bias AS
SELECT sweep_id, parameter, level,
       AVG(lot_grade_g_t) AS lot_grade_g_t, AVG(sample_grade_g_t) AS sample_grade_g_t,
       AVG(bias_pct) AS bias_mean_pct,
       CASE WHEN COUNT(*) > 1 THEN
         sqrt(MAX(0.0, (SUM(bias_pct * bias_pct) - COUNT(*) * AVG(bias_pct) * AVG(bias_pct))
                       / (COUNT(*) - 1)))
       END AS bias_sd_pct,
       COUNT(*) AS n,
       MIN(ordinal) AS first_ordinal, level_value
FROM v_job_bias
GROUP BY sweep_id, parameter, level;

-- Job counts per sweep and state, for dashboards that show progress.
CREATE VIEW v_sweep_progress AS
SELECT s.id AS sweep_id, s.name, s.scenario, s.scale, s.created_at,
       COUNT(j.id) AS jobs,
       SUM(j.state = 'queued') AS queued, SUM(j.state = 'leased') AS leased,
       SUM(j.state = 'done') AS done, SUM(j.state = 'failed') AS failed,
       SUM(j.state = 'cancelled') AS cancelled
FROM sweeps s LEFT JOIN jobs j ON j.sweep_id = s.id
GROUP BY s.id;
)sql";

// Schema 2: Gy's two stages per size group, delimitation and retention, and the mouth's
// account of what crossed the lips.
constexpr char kSchema2[] = R"sql(
-- NULL for a lab test's rows, for a group absent from the lot, and for results reported
-- before schema 2.
ALTER TABLE tallies ADD COLUMN ideal_mass_kg REAL;               -- Q_i W / V
ALTER TABLE tallies ADD COLUMN delimited_mass_kg REAL;           -- passed between the lips
ALTER TABLE tallies ADD COLUMN delimited_count INTEGER;
ALTER TABLE tallies ADD COLUMN ballistic_count INTEGER;          -- heading in from 2 d_max up
ALTER TABLE tallies ADD COLUMN turned_away_at_edges_count INTEGER;
ALTER TABLE tallies ADD COLUMN turned_away_in_clear_count INTEGER;
ALTER TABLE tallies ADD COLUMN gained_count INTEGER;

-- Gy's two stages per job and group: delimitation (what passed between the lips, of the
-- ideal increment) and retention (what the cutter kept of that), in %; absolute
-- extraction is their product.
CREATE VIEW v_job_delimitation AS
SELECT j.sweep_id, j.scenario, j.parameter, j.level, j.level_value, j.ordinal, j.replicate,
       j.id AS job_id, t.group_index, t.diameter_mm,
       t.ideal_mass_kg, t.delimited_mass_kg, t.sample_mass_kg,
       t.ballistic_count, t.delimited_count, t.sample_count,
       t.turned_away_at_edges_count, t.turned_away_in_clear_count, t.gained_count,
       100.0 * t.delimited_mass_kg / t.ideal_mass_kg AS delimitation_pct,
       CASE WHEN t.delimited_mass_kg > 0 THEN 100.0 * t.sample_mass_kg / t.delimited_mass_kg
       END AS retention_pct
FROM tallies t JOIN jobs j ON j.id = t.job_id
WHERE j.state = 'done' AND t.ideal_mass_kg > 0;

-- The same over the replicates of a level, pooled (sums, then ratios): a coarse group has
-- a few particles a run, and a run that delimited none of it has no retention.
CREATE VIEW v_delimitation AS
SELECT sweep_id, parameter, level, diameter_mm, COUNT(*) AS n,
       100.0 * SUM(delimited_mass_kg) / SUM(ideal_mass_kg) AS delimitation_pct,
       CASE WHEN SUM(delimited_mass_kg) > 0
            THEN 100.0 * SUM(sample_mass_kg) / SUM(delimited_mass_kg) END AS retention_pct,
       SUM(ballistic_count) AS ballistic_count, SUM(delimited_count) AS delimited_count,
       SUM(sample_count) AS sample_count,
       SUM(turned_away_at_edges_count) AS turned_away_at_edges_count,
       SUM(turned_away_in_clear_count) AS turned_away_in_clear_count,
       SUM(gained_count) AS gained_count,
       MIN(ordinal) AS first_ordinal, level_value, group_index
FROM v_job_delimitation
GROUP BY sweep_id, parameter, level, group_index;
)sql";

// Schema 3: the particle counts behind every extraction, the sweep's scale and 95 %
// confidence intervals in the per-level views.
constexpr char kSchema3[] = R"sql(
-- Student's t at 95 % two-sided for 1 to 20 degrees of freedom; beyond, 1.96 + 2.4 / dof
-- (within 0.002 of the exact value), as client/summary_stats.h.
CREATE TABLE student_t95 (dof INTEGER PRIMARY KEY, t REAL NOT NULL);
INSERT INTO student_t95 (dof, t) VALUES (1, 12.706), (2, 4.303), (3, 3.182), (4, 2.776), (5, 2.571), (6, 2.447), (7, 2.365), (8, 2.306), (9, 2.262), (10, 2.228), (11, 2.201), (12, 2.179), (13, 2.16), (14, 2.145), (15, 2.131), (16, 2.12), (17, 2.11), (18, 2.101), (19, 2.093), (20, 2.086);

-- An extraction rests on the particles behind it: the lot and sample counts summed over
-- the replicates stand beside it (one coarse particle moves Eq. 1 by 10 % or more when
-- fewer than 10 stand behind it).
DROP VIEW v_extraction;
CREATE VIEW v_extraction AS
SELECT a.*, a.sd_pct * COALESCE(t.t, 1.96 + 2.4 / (a.n - 1)) / sqrt(a.n) AS ci95_half_pct
FROM (SELECT e.sweep_id, sw.scale, e.parameter, e.level, e.diameter_mm,
             AVG(e.extraction_pct) AS mean_pct,
             CASE WHEN COUNT(*) > 1 THEN
               sqrt(MAX(0.0, (SUM(e.extraction_pct * e.extraction_pct)
                              - COUNT(*) * AVG(e.extraction_pct) * AVG(e.extraction_pct))
                             / (COUNT(*) - 1)))
             END AS sd_pct,
             COUNT(*) AS n,
             SUM(e.lot_count) AS lot_count, SUM(e.sample_count) AS sample_count,
             MIN(e.ordinal) AS first_ordinal, e.level_value, e.group_index
      FROM v_job_extraction e JOIN sweeps sw ON sw.id = e.sweep_id
      GROUP BY e.sweep_id, e.parameter, e.level, e.group_index) a
LEFT JOIN student_t95 t ON t.dof = a.n - 1;

-- The bias with its 95 % confidence interval over the replicates (NULL for one).
DROP VIEW v_bias;
CREATE VIEW v_bias AS
SELECT a.*, a.bias_sd_pct * COALESCE(t.t, 1.96 + 2.4 / (a.n - 1)) / sqrt(a.n)
              AS bias_ci95_half_pct
FROM (SELECT b.sweep_id, sw.scale, b.parameter, b.level,
             AVG(b.lot_grade_g_t) AS lot_grade_g_t, AVG(b.sample_grade_g_t) AS sample_grade_g_t,
             AVG(b.bias_pct) AS bias_mean_pct,
             CASE WHEN COUNT(*) > 1 THEN
               sqrt(MAX(0.0, (SUM(b.bias_pct * b.bias_pct)
                              - COUNT(*) * AVG(b.bias_pct) * AVG(b.bias_pct)) / (COUNT(*) - 1)))
             END AS bias_sd_pct,
             COUNT(*) AS n,
             MIN(b.ordinal) AS first_ordinal, b.level_value
      FROM v_job_bias b JOIN sweeps sw ON sw.id = b.sweep_id
      GROUP BY b.sweep_id, b.parameter, b.level) a
LEFT JOIN student_t95 t ON t.dof = a.n - 1;

DROP VIEW v_delimitation;
CREATE VIEW v_delimitation AS
SELECT d.sweep_id, sw.scale, d.parameter, d.level, d.diameter_mm, COUNT(*) AS n,
       100.0 * SUM(d.delimited_mass_kg) / SUM(d.ideal_mass_kg) AS delimitation_pct,
       CASE WHEN SUM(d.delimited_mass_kg) > 0
            THEN 100.0 * SUM(d.sample_mass_kg) / SUM(d.delimited_mass_kg) END AS retention_pct,
       SUM(d.ballistic_count) AS ballistic_count, SUM(d.delimited_count) AS delimited_count,
       SUM(d.sample_count) AS sample_count,
       SUM(d.turned_away_at_edges_count) AS turned_away_at_edges_count,
       SUM(d.turned_away_in_clear_count) AS turned_away_in_clear_count,
       SUM(d.gained_count) AS gained_count,
       MIN(d.ordinal) AS first_ordinal, d.level_value, d.group_index
FROM v_job_delimitation d JOIN sweeps sw ON sw.id = d.sweep_id
GROUP BY d.sweep_id, d.parameter, d.level, d.group_index;
)sql";


// Schema 4: the model against measurements. Measurement sets as imported (the scenario,
// condition and observable are names the client checked; the DB keeps them as text),
// named model versions with their parent, and every comparison with its rows.
constexpr char kSchema4[] = R"sql(
CREATE TABLE measurement_sets (
  id          INTEGER PRIMARY KEY,
  name        TEXT NOT NULL UNIQUE,
  source_file TEXT NOT NULL,          -- the file it was imported from
  imported_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE measurements (
  set_id     INTEGER NOT NULL REFERENCES measurement_sets(id),
  row_index  INTEGER NOT NULL,        -- 0-based, in the file's order
  line       INTEGER NOT NULL,        -- its line in the imported file
  scenario   TEXT NOT NULL,
  condition  TEXT NOT NULL,           -- 'name=value ...' by name; '' = the defaults
  observable TEXT NOT NULL,
  value      REAL NOT NULL,
  sd         REAL NOT NULL CHECK (sd > 0),
  repeats    INTEGER NOT NULL CHECK (repeats >= 1),
  unit       TEXT NOT NULL,
  source     TEXT NOT NULL,
  PRIMARY KEY (set_id, row_index),
  UNIQUE (set_id, scenario, condition, observable)
);

CREATE TABLE model_versions (
  id         INTEGER PRIMARY KEY,
  name       TEXT NOT NULL UNIQUE,
  spec       TEXT NOT NULL,           -- the full model spec, every parameter written out
  parent     TEXT REFERENCES model_versions(name),
  note       TEXT NOT NULL DEFAULT '',
  created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE comparisons (
  id              INTEGER PRIMARY KEY,
  model           TEXT NOT NULL REFERENCES model_versions(name),
  measurement_set TEXT NOT NULL REFERENCES measurement_sets(name),
  scale           TEXT NOT NULL,
  kernel_version  TEXT NOT NULL,
  replicates      INTEGER NOT NULL,
  sweep_id        INTEGER REFERENCES sweeps(id),   -- the runs it rests on
  chi2            REAL NOT NULL,
  dof             INTEGER NOT NULL,
  created_at      TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE comparison_rows (
  comparison_id INTEGER NOT NULL REFERENCES comparisons(id),
  row_index     INTEGER NOT NULL,
  scenario      TEXT NOT NULL,
  condition     TEXT NOT NULL,
  observable    TEXT NOT NULL,
  measured      REAL NOT NULL,
  sd            REAL NOT NULL,        -- as measured: the spread of the repeats
  repeats       INTEGER NOT NULL,
  u             REAL NOT NULL,        -- the measured value's standard uncertainty, sd / sqrt(repeats)
  predicted     REAL,                 -- NULL: no replicate gave a value
  se            REAL,                 -- NULL: fewer than 3 replicates, not estimated
  n             INTEGER NOT NULL,     -- replicates behind the prediction
  z             REAL,
  PRIMARY KEY (comparison_id, row_index)
);

-- One row per comparison: the model version (and its parent), the set, chi^2 per degree
-- of freedom, oldest model first (the error falling as effects are added).
CREATE VIEW v_comparisons AS
SELECT c.id AS comparison_id, c.model, m.parent, m.created_at AS model_created_at,
       c.measurement_set, c.scale, c.kernel_version, c.replicates, c.sweep_id,
       c.chi2, c.dof, CASE WHEN c.dof > 0 THEN c.chi2 / c.dof END AS chi2_per_dof,
       c.created_at
FROM comparisons c JOIN model_versions m ON m.name = c.model;
)sql";

// Schema 5: what the feed put on the belt of each group, the stream's composition that
// Eq. 1 without the fundamental sampling error weighs the mouth's capture against.
constexpr char kSchema5[] = R"sql(
ALTER TABLE tallies ADD COLUMN fed_mass_kg REAL;  -- NULL for results reported before it
)sql";

}  // namespace

const std::vector<Migration>& Migrations() {
  static const std::vector<Migration> migrations = {
      {1, "sweeps, jobs, results, tallies, observables; v_extraction and v_bias", kSchema1},
      {2, "tallies: Gy's delimitation and the mouth's account; v_job_delimitation, v_delimitation",
       kSchema2},
      {3,
       "counts beside every extraction; scale and 95 % CI in v_extraction, v_bias, v_delimitation",
       kSchema3},
      {4, "measurement sets, model versions, comparisons; v_comparisons", kSchema4},
      {5, "tallies: the fed mass of each size group", kSchema5},
  };
  return migrations;
}

}  // namespace crosscut::db

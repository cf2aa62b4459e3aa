#include "storage/schema.h"

namespace drc::storage {

const std::vector<std::string>& Migrations() {
  static const std::vector<std::string> kMigrations = {
      // 0 -> 1: the base schema.
      R"sql(
CREATE TABLE arms (
  arm_id TEXT PRIMARY KEY,
  backend TEXT NOT NULL DEFAULT '',
  task TEXT NOT NULL DEFAULT '',
  object TEXT NOT NULL DEFAULT '',
  capabilities TEXT NOT NULL DEFAULT '',
  boot_id INTEGER NOT NULL DEFAULT 0,
  first_seen_ns INTEGER NOT NULL DEFAULT 0,
  last_seen_ns INTEGER NOT NULL DEFAULT 0,
  method INTEGER NOT NULL DEFAULT 0,
  decay_rate REAL NOT NULL DEFAULT 0,
  motion_scale REAL NOT NULL DEFAULT 0
);
CREATE TABLE episodes (
  episode_id TEXT PRIMARY KEY,
  arm_id TEXT NOT NULL DEFAULT '',
  task TEXT NOT NULL DEFAULT '',
  object TEXT NOT NULL DEFAULT '',
  policy_version TEXT NOT NULL DEFAULT '',
  method INTEGER NOT NULL DEFAULT 0,
  decay_rate REAL NOT NULL DEFAULT 0,
  dataset_tag INTEGER NOT NULL DEFAULT 0,
  round INTEGER NOT NULL DEFAULT 0,
  seed INTEGER NOT NULL DEFAULT 0,
  label TEXT NOT NULL DEFAULT '',
  has_start INTEGER NOT NULL DEFAULT 0,
  ended INTEGER NOT NULL DEFAULT 0,
  score REAL NOT NULL DEFAULT -1,
  outcome TEXT NOT NULL DEFAULT '',
  reported_step_count INTEGER NOT NULL DEFAULT 0,
  reported_intervention_steps INTEGER NOT NULL DEFAULT 0,
  start_ns INTEGER NOT NULL DEFAULT 0,
  end_ns INTEGER NOT NULL DEFAULT 0
);
CREATE TABLE steps (
  episode_id TEXT NOT NULL,
  step_index INTEGER NOT NULL,
  stamp_ns INTEGER NOT NULL,
  features BLOB,
  gp_x REAL, gp_y REAL, gp_z REAL, gp_qw REAL, gp_qx REAL, gp_qy REAL, gp_qz REAL,
  gp_open REAL,
  pa_x REAL, pa_y REAL, pa_z REAL, pa_qw REAL, pa_qx REAL, pa_qy REAL, pa_qz REAL,
  pa_open REAL,
  off_dx REAL, off_dy REAL, off_dz REAL, off_rx REAL, off_ry REAL, off_rz REAL,
  decay REAL,
  ea_x REAL, ea_y REAL, ea_z REAL, ea_qw REAL, ea_qx REAL, ea_qy REAL, ea_qz REAL,
  ea_open REAL,
  pedal INTEGER NOT NULL,
  mode INTEGER NOT NULL,
  method INTEGER NOT NULL,
  policy_version TEXT NOT NULL,
  safety_flags INTEGER NOT NULL,
  PRIMARY KEY (episode_id, step_index)
) WITHOUT ROWID;
CREATE TABLE step_frames (
  episode_id TEXT NOT NULL,
  step_index INTEGER NOT NULL,
  camera TEXT NOT NULL,
  width_px INTEGER NOT NULL,
  height_px INTEGER NOT NULL,
  jpeg BLOB,
  path TEXT,
  PRIMARY KEY (episode_id, step_index, camera)
) WITHOUT ROWID;
CREATE TABLE policies (
  version TEXT PRIMARY KEY,
  parent_version TEXT NOT NULL DEFAULT '',
  training_job_id TEXT NOT NULL DEFAULT '',
  sha256_hex TEXT NOT NULL,
  size_bytes INTEGER NOT NULL,
  model TEXT NOT NULL DEFAULT '',
  task TEXT NOT NULL DEFAULT '',
  metrics_json TEXT NOT NULL DEFAULT '{}',
  artifact BLOB NOT NULL,
  created_ns INTEGER NOT NULL
);
CREATE TABLE training_jobs (
  job_id TEXT PRIMARY KEY,
  state INTEGER NOT NULL,
  trigger TEXT NOT NULL DEFAULT '',
  task TEXT NOT NULL DEFAULT '',
  base_policy_version TEXT NOT NULL DEFAULT '',
  deploy_on_success INTEGER NOT NULL DEFAULT 0,
  dataset_json TEXT NOT NULL DEFAULT '',
  config_json TEXT NOT NULL DEFAULT '',
  epoch INTEGER NOT NULL DEFAULT 0,
  total_epochs INTEGER NOT NULL DEFAULT 0,
  loss REAL NOT NULL DEFAULT 0,
  eta_s REAL NOT NULL DEFAULT 0,
  result_policy_version TEXT NOT NULL DEFAULT '',
  error TEXT NOT NULL DEFAULT '',
  created_ns INTEGER NOT NULL DEFAULT 0,
  started_ns INTEGER NOT NULL DEFAULT 0,
  finished_ns INTEGER NOT NULL DEFAULT 0
);
CREATE TABLE audit_log (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  stamp_ns INTEGER NOT NULL,
  actor TEXT NOT NULL,
  arm_id TEXT NOT NULL DEFAULT '',
  action TEXT NOT NULL,
  detail TEXT NOT NULL DEFAULT ''
);
CREATE TABLE arm_rollout (
  arm_id TEXT PRIMARY KEY,
  desired_version TEXT NOT NULL DEFAULT '',
  acked_version TEXT NOT NULL DEFAULT '',
  pending_version TEXT NOT NULL DEFAULT '',
  error TEXT NOT NULL DEFAULT '',
  updated_ns INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX episodes_by_start ON episodes (start_ns DESC, episode_id DESC);
)sql",
      // 1 -> 2: server bookkeeping and the indexes the dataset and stats queries use.
      R"sql(
CREATE TABLE meta (
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL
);
CREATE INDEX episodes_by_task_tag ON episodes (task, dataset_tag, ended);
CREATE INDEX audit_by_arm ON audit_log (arm_id, id DESC);
)sql",
      // 2 -> 3: step segments (core::ClassifyStep, computed on insert; existing rows filled in
      // by the same rule: pedal held -> held under DRC (method 1) else takeover; released DRC
      // with decay factor >= 0.1 -> decaying; else autonomous) and the operator's outcome mark.
      R"sql(
ALTER TABLE steps ADD COLUMN segment INTEGER NOT NULL DEFAULT 0;
UPDATE steps SET segment = CASE
  WHEN pedal = 1 AND method = 1 THEN 2
  WHEN pedal = 1 THEN 4
  WHEN method = 1 AND decay >= 0.1 THEN 3
  ELSE 1 END;
ALTER TABLE episodes ADD COLUMN operator_outcome TEXT NOT NULL DEFAULT '';
)sql",
      // 3 -> 4: the backend's failure cause of an ended episode (unknown for older rows).
      R"sql(
ALTER TABLE episodes ADD COLUMN failure TEXT NOT NULL DEFAULT '';
)sql",
      // 4 -> 5: whether a policy drove the step (StepRecord.policy_action_missing). Older rows
      // read 0: their arms did not say, and stored the executed action as the policy's then.
      R"sql(
ALTER TABLE steps ADD COLUMN pa_missing INTEGER NOT NULL DEFAULT 0;
)sql",
  };
  return kMigrations;
}

}  // namespace drc::storage

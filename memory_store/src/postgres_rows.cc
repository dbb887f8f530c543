#include "postgres_rows.h"

#include "postgres_schema.h"

namespace locomem::memory {
namespace {

using pg::Param;

constexpr const char* kInsertEventPrefix =
    "INSERT INTO ltm_events(id, namespace, session_id, mode, confirmed_mode, category, confidence, "
    "vagueness, discrepancy, importance_score, command, summary, captured_at, base_importance, "
    "last_reinforced, importance, access_count, text_embedding, image_embedding, label_source, "
    "frame_set) VALUES ";

}  // namespace

std::string InsertEventSql() {
  return std::string(kInsertEventPrefix) +
         "($1,$2,$3,$4,$5,$6,$7,$8,$9,$10,$11,$12,$13,$14,$15,$16,$17,$18,$19,$20,$21)";
}

std::string MultiRowInsertSql(std::size_t rows) {
  std::string sql = kInsertEventPrefix;
  for (std::size_t r = 0; r < rows; ++r) {
    sql += r == 0 ? "(" : ",(";
    for (int c = 0; c < kEventParams; ++c) {
      if (c > 0) sql += ',';
      sql += '$' + std::to_string(r * kEventParams + static_cast<std::size_t>(c) + 1);
    }
    sql += ')';
  }
  return sql + " RETURNING id, row_id";
}

std::vector<Param> EventParams(const LtmEvent& e, double base, const LtmEvent& vectors) {
  return {Param::Text(e.id),
          Param::Text(e.ns),
          Param::Text(e.session_id),
          Param::Int(static_cast<std::int64_t>(e.mode)),
          e.confirmed_mode ? Param::Int(static_cast<std::int64_t>(*e.confirmed_mode)) : Param::Null(),
          Param::Int(static_cast<std::int64_t>(e.category)),
          Param::Double(e.scores.confidence),
          Param::Double(e.scores.vagueness),
          Param::Double(e.scores.discrepancy),
          Param::Double(e.scores.importance),
          Param::Text(e.command),
          Param::Text(e.summary),
          Param::Double(e.timestamp),
          Param::Double(base),
          Param::Double(e.last_reinforced),
          Param::Double(e.importance),
          Param::Int(e.access_count),
          Param::Floats(vectors.text_embedding),
          Param::Floats(vectors.image_embedding),
          Param::Int(static_cast<std::int64_t>(e.label_source)),
          vectors.frame_set.empty() ? Param::Null() : Param::Floats(vectors.frame_set)};
}

Result<RecordRow> ReadRow(const pg::Rows& r, int i, bool with_embeddings) {
  RecordRow out;
  LtmEvent& e = out.event;
  out.row = r.Int(i, 0);
  e.id = r.Bytes(i, 1);
  e.ns = r.Bytes(i, 2);
  e.session_id = r.Bytes(i, 3);
  e.mode = static_cast<Mode>(r.Int(i, 4));
  if (!r.IsNull(i, 5)) e.confirmed_mode = static_cast<Mode>(r.Int(i, 5));
  e.category = static_cast<LtmCategory>(r.Int(i, 6));
  e.scores.confidence = r.Double(i, 7);
  e.scores.vagueness = r.Double(i, 8);
  e.scores.discrepancy = r.Double(i, 9);
  e.scores.importance = r.Double(i, 10);
  e.command = r.Bytes(i, 11);
  e.summary = r.Bytes(i, 12);
  e.timestamp = r.Double(i, 13);
  out.base_importance = r.Double(i, 14);
  e.last_reinforced = r.Double(i, 15);
  e.importance = r.Double(i, 16);
  e.access_count = r.Int(i, 17);
  const auto source = r.Int(i, 18);
  e.label_source = source >= 0 && source <= 2 ? static_cast<LabelSource>(source) : LabelSource::kPrediction;
  LOCOMEM_ASSIGN_OR_RETURN(e.frame_set, r.Floats(i, kPgFrameSetColumn));
  if (with_embeddings) {
    LOCOMEM_ASSIGN_OR_RETURN(e.text_embedding, r.Floats(i, kPgAfterEventColumns));
    LOCOMEM_ASSIGN_OR_RETURN(e.image_embedding, r.Floats(i, kPgAfterEventColumns + 1));
  }
  return out;
}

StoredModel ReadModel(const pg::Rows& r, int i) {
  StoredModel m;
  m.ns = r.Bytes(i, 0);
  m.kind = static_cast<ModelKind>(r.Int(i, 1));
  m.version = r.Int(i, 2);
  m.id = r.Bytes(i, 3);
  m.body = r.Bytes(i, 4);
  m.description = r.Bytes(i, 5);
  m.created_at = r.Double(i, 6);
  return m;
}

}  // namespace locomem::memory

// The REST routes of the decision records (docs/DECISIONS.md, "Access"):
// the guard has checked the token and the route's capability before they run;
// DecisionAccess decides which records the caller sees.
#include <httplib.h>

#include <chrono>

#include "locomem/prediction/http_gateway.h"
#include "locomem/prediction/rest_decisions.h"
#include "locomem/rest/http_error.h"
#include "locomem/rest/http_guard.h"

namespace locomem::prediction {

void HttpGateway::DecisionRoutes(rest::HttpGuard& guard) {
  auto access = options_.decisions ? options_.decisions
                                   : DecisionAccess::Unavailable("no decision record reader was configured");
  // Runs `answer` (which returns the JSON body or the error) for an admitted caller.
  auto route = [this, access](std::string name, auto answer) {
    return [this, access, name = std::move(name), answer](const httplib::Request& req, httplib::Response& res,
                                                          const rest::Caller& caller) {
      const auto start = std::chrono::steady_clock::now();
      Result<std::string> body = answer(*access, caller.principal().get(), req);
      if (body.ok()) {
        res.status = 200;
        res.set_content(*body, "application/json");
      } else {
        rest::WriteHttpError(res, body.status());
      }
      metrics_.ObserveHttp(name, req.method, res.status,
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    };
  };

  guard.Get("/v1/decisions",
            route("/v1/decisions",
                  [](DecisionAccess& decisions, const security::Principal* caller,
                     const httplib::Request& req) -> Result<std::string> {
                    LOCOMEM_ASSIGN_OR_RETURN(const DecisionListRequest r, ParseDecisionListQuery(req.params));
                    LOCOMEM_ASSIGN_OR_RETURN(const DecisionListPage page, decisions.List(caller, r));
                    return DecisionPageJson(page);
                  }));
  guard.Get(R"(/v1/decisions/([^/]+))",
            route("/v1/decisions/{event_id}",
                  [](DecisionAccess& decisions, const security::Principal* caller,
                     const httplib::Request& req) -> Result<std::string> {
                    LOCOMEM_ASSIGN_OR_RETURN(const std::string ns, ParseDecisionGetQuery(req.params));
                    LOCOMEM_ASSIGN_OR_RETURN(const memory::DecisionRecord record,
                                             decisions.Get(caller, ns, req.matches[1]));
                    // Who may see the record may see what was said about it.
                    LOCOMEM_ASSIGN_OR_RETURN(const auto feedback,
                                             decisions.FeedbackOf(record.ns, record.event_id));
                    return DecisionRecordJson(record, &feedback);
                  }));
}

}  // namespace locomem::prediction

/* covplan's side of the OMPL peer harness: a scenario file's joint-space problem, with covplan's
 * own collision rules, metric, goal set and record format (covplan-peer/src/lib.rs documents each
 * function). Configurations are arrays of covplan_peer_joints() angles, radians. */
#ifndef COVPLAN_PEER_H
#define COVPLAN_PEER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct Peer CovplanPeer;

typedef struct {
    uint64_t job;
    const char *planner;
    uint64_t seed;
    uint32_t run;
    int solved;
    double cost;                /* the planner's path, NaN when not solved */
    double executed;            /* the simplified path, NaN when not solved */
    uint64_t path_edges;
    double time_total;          /* seconds */
    double time_first_solution; /* seconds, NaN when none */
    uint64_t vertices;
    const char *error;          /* NULL when none */
    const char *version;
} CovplanPeerRecord;

CovplanPeer *covplan_peer_open(const char *path, char *error, size_t error_len);
void covplan_peer_close(CovplanPeer *peer);
size_t covplan_peer_joints(const CovplanPeer *peer);
const char *covplan_peer_problem(const CovplanPeer *peer);
void covplan_peer_start(const CovplanPeer *peer, double *q);
int covplan_peer_joint_range(const CovplanPeer *peer, size_t joint, double *lower, double *upper);
void covplan_peer_sigma(const CovplanPeer *peer, double *row_major);
int covplan_peer_state_free(const CovplanPeer *peer, const double *q);
int covplan_peer_motion_free(const CovplanPeer *peer, const double *from, const double *to);
double covplan_peer_distance(const CovplanPeer *peer, const double *a, const double *b);
size_t covplan_peer_goal_configurations(const CovplanPeer *peer, const double *free_joints,
                                        double *out);
double covplan_peer_goal_bound(const CovplanPeer *peer, const double *q);
int covplan_peer_at_goal(const CovplanPeer *peer, const double *q);
double covplan_peer_least_motion(const CovplanPeer *peer);
void covplan_peer_reset_counters(const CovplanPeer *peer);
double covplan_peer_path_length(const CovplanPeer *peer, const double *states, size_t count,
                                char *error, size_t error_len);
int covplan_peer_write_record(const CovplanPeer *peer, const char *file,
                              const CovplanPeerRecord *record, char *error, size_t error_len);

#ifdef __cplusplus
}
#endif

#endif

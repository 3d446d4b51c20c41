/* Energy tank (see imp_tank.h). */
#include "host/impedance/imp_tank.h"

#include <assert.h>
#include <math.h>

void imp_tank_init(imp_tank *tank, const imp_tank_settings *set)
{
    assert(set->t_min_j > 0.0 && set->t_min_j <= set->t_init_j && set->t_init_j <= set->t_max_j);
    *tank = (imp_tank){.t_j = set->t_init_j};
}

/* Add up to e_j without crossing t_max_j (sigma of (8), with the last step clipped so that T
 * stays within the bound rather than overshooting it by one cycle). */
static double store(imp_tank *tank, const imp_tank_settings *set, double e_j)
{
    double room = set->t_max_j - tank->t_j;
    double in = (e_j < room) ? e_j : room;
    if (in < 0.0) in = 0.0;
    tank->t_j += in;
    tank->heat_j += e_j - in;
    return in;
}

double imp_tank_fill(imp_tank *tank, const imp_tank_settings *set, double e_j)
{
    assert(e_j >= 0.0);
    double in = store(tank, set, e_j);
    tank->filled_j += in;
    return e_j - in;
}

bool imp_tank_pay(imp_tank *tank, const imp_tank_settings *set, double cost_j)
{
    assert(cost_j >= 0.0);
    if (tank->t_j - cost_j < set->t_min_j) {
        ++tank->n_refused;
        return false;
    }
    tank->t_j -= cost_j;
    tank->paid_j += cost_j;
    return true;
}

double imp_tank_release(imp_tank *tank, const imp_tank_settings *set, double e_j)
{
    assert(e_j >= 0.0);
    if (!set->refund) {
        tank->heat_j += e_j;
        return e_j;
    }
    double in = store(tank, set, e_j);
    tank->refunded_j += in;
    return e_j - in;
}

double imp_tank_x(const imp_tank *tank)
{
    return sqrt(2.0 * tank->t_j);
}

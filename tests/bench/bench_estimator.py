"""Cost of the hand tracker: one predict+update, one predict-to-now; vs plain numpy."""
import timeit

import numpy as np

from assist_estimator.hand_kalman import HandKalman


class NumpyCV:
    """The same constant-velocity filter (H = I, Joseph update) in plain numpy, no checks."""

    def __init__(self, q, r):
        self.x, self.P = np.zeros(6), np.eye(6)
        self.Q1, self.R, self.F = np.eye(6) * q / 0.1, np.eye(6) * r, np.eye(6)

    def step(self, dt, z):
        F = self.F
        F[0, 3] = F[1, 4] = F[2, 5] = dt
        x, P = F @ self.x, F @ self.P @ F.T + self.Q1 * dt
        S = P + self.R
        K = np.linalg.solve(S, P).T
        self.x = x + K @ (z - x)
        IK = np.eye(6) - K
        self.P = IK @ P @ IK.T + K @ self.R @ K.T

    def predict(self, dt):
        F = self.F
        F[0, 3] = F[1, 4] = F[2, 5] = dt
        return F @ self.x, F @ self.P @ F.T + self.Q1 * dt


def run():
    rng = np.random.default_rng(0)
    z = rng.standard_normal((100000, 6)) * 0.01
    out = []
    for measure in ('position_velocity', 'position'):
        kf = HandKalman(q=0.1, r=10.0, measure=measure)
        kf.update(0.0, z[0, :3], z[0, 3:])
        i = [1]

        def upd():
            k = i[0]
            i[0] += 1
            kf.update(0.1 * k, z[k % 100000, :3], z[k % 100000, 3:])

        n = 3000
        t_upd = min(timeit.repeat(upd, number=n, repeat=3)) / n
        t_pred = min(timeit.repeat(lambda: kf.predict_to(kf.t_state + 0.002), number=n, repeat=3)) / n
        out.append({'name': f'hand_kalman.predict_update[{measure}]', 'value': t_upd * 1e6, 'unit': 'us',
                    'compared_with': 'goal < 30 us (1 kHz tracker)'})
        out.append({'name': f'hand_kalman.predict_to_now[{measure}]', 'value': t_pred * 1e6, 'unit': 'us',
                    'compared_with': 'goal < 30 us (1 kHz tracker)'})
    ref = NumpyCV(0.1, 10.0)
    j = [0]

    def np_step():
        j[0] += 1
        ref.step(0.1, z[j[0] % 100000])

    n = 3000
    t_np = min(timeit.repeat(np_step, number=n, repeat=3)) / n
    t_np_pred = min(timeit.repeat(lambda: ref.predict(0.002), number=n, repeat=3)) / n
    t_ours = out[0]['value'] * 1e-6
    out.append({'name': 'numpy_cv.predict_update', 'value': t_np * 1e6, 'unit': 'us',
                'compared_with': f'hand_kalman (filterpy + checks) / numpy = {t_ours / t_np:.2f}'})
    out.append({'name': 'numpy_cv.predict', 'value': t_np_pred * 1e6, 'unit': 'us',
                'compared_with': f"hand_kalman.predict_to / numpy = {out[1]['value'] * 1e-6 / t_np_pred:.2f}"})
    return out


if __name__ == '__main__':
    for row in run():
        print(row)

"""The A3C losses by hand: n-step returns and the article's one-step advantage."""
import pytest
import torch

from afrlift.control.rollout import a3c_losses, discounted_returns


def test_discounted_returns_by_hand():
    r = discounted_returns([1.0, -1.0, 2.0], bootstrap=0.5, gamma=0.9)
    # R2 = 2 + 0.9*0.5 = 2.45; R1 = -1 + 0.9*2.45 = 1.205; R0 = 1 + 0.9*1.205 = 2.0845
    torch.testing.assert_close(r, torch.tensor([2.0845, 1.205, 2.45]))


def test_one_step_advantage_is_r_plus_gamma_v_next_minus_v():
    logits = torch.zeros(1, 5, requires_grad=True)
    value = torch.tensor([0.3], requires_grad=True)
    out = a3c_losses(logits, value, torch.tensor([2]), [1.0], bootstrap=0.8, gamma=0.99,
                     entropy_coef=0.0, value_coef=0.5)
    adv = 1.0 + 0.99 * 0.8 - 0.3
    assert float(out.value.detach()) == pytest.approx(0.5 * adv ** 2, rel=1e-6)
    assert float(out.policy.detach()) == pytest.approx(-torch.log(torch.tensor(0.2)).item() * adv, rel=1e-6)
    assert float(out.total.detach()) == pytest.approx(float(out.policy.detach()) + 0.5 * float(out.value.detach()), rel=1e-6)
    out.total.backward()
    # policy gradient raises the logit of the taken action when the advantage is positive
    assert logits.grad[0, 2] < 0


def test_entropy_bonus_lowers_the_loss_of_a_uniform_policy():
    args = (torch.zeros(3, 5), torch.zeros(3), torch.tensor([0, 1, 2]), [0.0] * 3, 0.0, 0.99)
    assert float(a3c_losses(*args, 0.1, 0.5).policy.detach()) < float(a3c_losses(*args, 0.0, 0.5).policy.detach())
